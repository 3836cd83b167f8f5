"""The case file: TOML schema and validation, numerics presets, particle and memory budget."""
