"""PPE source terms: the right-hand side of -lap p."""
