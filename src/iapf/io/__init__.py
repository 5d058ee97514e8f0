"""Readers and writers of map, scenario and path files. Nothing below io imports it."""
