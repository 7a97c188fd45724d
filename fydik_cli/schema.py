"""The JSON Schema of the scenario format, generated from the pydantic models."""

from __future__ import annotations

import json

SCHEMA_ID = "https://fydik.example/schemas/scenario.schema.json"


def scenario_schema() -> dict:
    from .scenario.models import Scenario

    schema = Scenario.model_json_schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID, **schema}


def schema_text() -> str:
    return json.dumps(scenario_schema(), indent=2, sort_keys=False) + "\n"
