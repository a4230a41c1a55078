"""Bundled model files (TOML); load them with :func:`symfish.model.load_model`."""
