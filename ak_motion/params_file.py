"""ak_motion's ROS 2 params files (`ak_motion: ros__parameters: {locus: value}`): the default set and the
material library's entries share this format and this one reader."""
from __future__ import annotations

import os
import pathlib

import yaml

from ak_motion.loci import NAMES, GenomeError, check_genome

NODE_NAME = "ak_motion"


class ParamsFileError(ValueError):
    """A params file that is not a complete, valid genome; the message names the file and the problem."""


def parse_params(text: str, source: str = "<text>") -> dict[str, float | int]:
    """The validated 36-locus genome of a params file's text."""
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ParamsFileError(f"{source} is not valid YAML: {error}") from None
    if not isinstance(document, dict) or NODE_NAME not in document:
        raise ParamsFileError(f"{source} must have a top-level '{NODE_NAME}' key")
    node = document[NODE_NAME]
    if not isinstance(node, dict) or not isinstance(node.get("ros__parameters"), dict):
        raise ParamsFileError(f"{source} must have a '{NODE_NAME}: ros__parameters:' mapping")
    parameters = node["ros__parameters"]
    unknown = sorted(str(k) for k in parameters if k not in NAMES)
    if unknown:
        raise ParamsFileError(f"{source} has unknown parameters: {', '.join(unknown)}")
    try:
        return check_genome(parameters)
    except GenomeError as error:
        raise ParamsFileError(f"{source}: {error}") from None


def read_params(path: str | os.PathLike) -> dict[str, float | int]:
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ParamsFileError(f"cannot read params file {path}: {error}") from None
    return parse_params(text, source=str(path))
