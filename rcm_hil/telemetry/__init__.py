"""Telemetry over Zenoh: key space, messages, their JSON encoding, publisher and liveliness."""
