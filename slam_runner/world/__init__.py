"""The worlds a robot explores: the model and its YAML spec, worlds derived from saved maps, the built-in ones."""
