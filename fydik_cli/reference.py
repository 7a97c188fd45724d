"""The scenario format's key tables: kept at this name for the Python API; the renderer lives
with the models it documents (scenario/reference.py), so that the scenario package does not
import upward."""

from .scenario.reference import (
    HEADER,
    format_models,
    generator_models,
    generators_markdown,
    markdown,
    model_table,
    type_name,
)

__all__ = ["HEADER", "format_models", "generator_models", "generators_markdown", "markdown", "model_table", "type_name"]
