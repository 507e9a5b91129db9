"""Strict configuration: YAML files converted into typed frozen dataclasses."""
