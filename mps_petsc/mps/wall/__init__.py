"""Wall conditions: what the wall rows of the PPE and the dummy layers behind them carry."""
