"""What `fydik expand` prints: a scenario's data with --set overrides applied and its
generators, supports and selections expanded (expand.py), written as YAML."""

from __future__ import annotations

import yaml

from ..errors import ScenarioError
from .expand import expand
from .overrides import apply_overrides
from .parameters import resolve_parameters
from .yamlsource import parse


def expanded_data(text: str, overrides=()) -> dict:
    """The data of a scenario's YAML text with --set overrides applied and generators,
    supports and selections expanded (what `fydik expand` prints). The text must be a
    valid scenario (load it first to report its problems)."""
    source = parse(text)
    data = source.data
    problems = apply_overrides(data, overrides, source.values)
    parameters, found = resolve_parameters(data.get("parameters"))
    data, more = expand(data, parameters, source)
    if problems or found or more:
        raise ScenarioError(problems + found + more)
    return data


class _Flow(dict):
    """A mapping written on one line."""


class _FlowList(list):
    """A list written on one line."""


def to_yaml(data: dict, header: str = "") -> str:
    """YAML of scenario data: top-level keys in block style, each list entry on one line."""

    class Dumper(yaml.SafeDumper):
        pass

    Dumper.add_representer(_Flow, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", v.items(), flow_style=True))
    Dumper.add_representer(_FlowList, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True))

    def flow(value):
        if isinstance(value, dict):
            return _Flow({k: flow(v) for k, v in value.items()})
        if isinstance(value, list):
            return _FlowList(flow(v) for v in value)
        return value

    def block(value, depth):
        if isinstance(value, dict):
            return {k: (block(v, depth + 1) if depth < 1 else flow(v)) for k, v in value.items()}
        if isinstance(value, list):
            if all(not isinstance(v, (dict, list)) for v in value):
                return _FlowList(value)
            return [flow(v) for v in value]
        return value

    body = yaml.dump(
        block(data, 0), Dumper=Dumper, sort_keys=False, allow_unicode=True, width=1 << 20, default_flow_style=False
    )
    return header + body
