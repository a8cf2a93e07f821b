"""The material library: one evolved genome per floor and controller, as an ak_motion params file.

`<library>/<floor>/<controller>.yaml` is a ROS 2 parameters file for the ak_motion node
(`ak_motion: ros__parameters: <locus>: value` for all 36 Table 1 loci), so it can be passed to the
node with --params-file as it is, with a comment header saying where it came from. Files are
written atomically (temporary file in the same directory, then rename), so a reader never sees a
half-written entry.
"""
from __future__ import annotations

import math
import os
import pathlib
import re
import tempfile
from typing import Mapping

from ak_motion.loci import NAMES, GenomeError, check_genome
from ak_motion.params_file import NODE_NAME, ParamsFileError, parse_params, read_params
from nao_evo.controllers import check_controller

_NAME = re.compile(r"^[A-Za-z0-9_-]+$")


class LibraryError(ValueError):
    """A library entry that cannot be written or read; the message names the problem."""


def entry_path(library: str | os.PathLike, floor: str, controller: str) -> pathlib.Path:
    check_controller(controller)
    if not isinstance(floor, str) or not _NAME.match(floor):
        raise LibraryError(f"floor must be a name of letters, digits, '_' or '-', got {floor!r}")
    return pathlib.Path(library) / floor / f"{controller}.yaml"


def format_entry(genome: Mapping[str, float], run_id: str, fitness: float, floor: str,
                 controller: str) -> str:
    """The YAML text of one entry (header comments, then the 36 loci in Table 1 order)."""
    try:
        values = check_genome(genome)
    except GenomeError as error:
        raise LibraryError(f"cannot write a library entry: {error}") from None
    extra = sorted(set(genome) - set(NAMES))
    if extra:
        raise LibraryError(f"cannot write a library entry: unknown loci {', '.join(extra)}")
    one_line = {"run_id": str(run_id), "floor": floor, "controller": controller}
    if any("\n" in v for v in one_line.values()):
        raise LibraryError("run_id, floor and controller must be single-line strings")
    lines = [
        "# nao_evo material library entry: evolved ak_motion walk parameters (Table 1 loci)",
        f"# run_id: {run_id}",
        f"# fitness: {float(fitness)!r} (Formula 1, lower is better)",
        f"# floor: {floor}",
        f"# controller: {controller}",
        f"{NODE_NAME}:",
        "  ros__parameters:",
    ]
    lines += [f"    {name}: {_yaml_number(value)}" for name, value in values.items()]
    return "\n".join(lines) + "\n"


def _yaml_number(value: float | int) -> str:
    """repr keeps a float exact; YAML 1.1 (PyYAML, ROS) only reads it as a float with a '.'."""
    if isinstance(value, int):
        return str(value)
    text = repr(float(value))
    if "." not in text:
        mantissa, _, exponent = text.partition("e")
        text = f"{mantissa}.0" + (f"e{exponent}" if exponent else "")
    return text


def write_entry(library: str | os.PathLike, floor: str, controller: str, genome: Mapping[str, float],
                run_id: str, fitness: float) -> pathlib.Path:
    """Write (or replace) `<library>/<floor>/<controller>.yaml` atomically; return its path."""
    if not math.isfinite(fitness):
        raise LibraryError(f"fitness must be finite, got {fitness!r}")
    path = entry_path(library, floor, controller)
    text = format_entry(genome, run_id, fitness, floor, controller)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def read_entry(path: str | os.PathLike) -> dict[str, float | int]:
    """The validated genome of a library entry (or any ak_motion params file holding all 36 loci)."""
    try:
        return read_params(path)
    except ParamsFileError as error:
        raise LibraryError(str(error)) from None


def parse_entry(text: str, source: str = "<text>") -> dict[str, float | int]:
    try:
        return parse_params(text, source)
    except ParamsFileError as error:
        raise LibraryError(str(error)) from None
