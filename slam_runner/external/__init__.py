"""Runs made by external programs a worker's owner configures: command pipelines and RTAB-Map's tools."""
