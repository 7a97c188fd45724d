"""Declare: the scenario format (pydantic models) and its loading from YAML."""

from .loader import LoadedScenario, load_data, load_file, load_text
from .models import Scenario
from .paths import parse_path

__all__ = ["LoadedScenario", "Scenario", "load_data", "load_file", "load_text", "parse_path"]
