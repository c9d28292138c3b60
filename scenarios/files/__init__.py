"""The TOML file formats: structure files, scenario files and sweep files, each parsed into validated
objects with errors that name file, field and value.
"""
