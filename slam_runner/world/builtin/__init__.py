"""The built-in worlds (YAML) and the saved maps some are derived from."""
