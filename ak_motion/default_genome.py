"""The hand-tuned default genome, read from config/ak_motion_default.yaml (a ROS 2 params file)."""
from __future__ import annotations

from pathlib import Path

from ak_motion.params_file import read_params


def default_config_path() -> Path:
    """config/ak_motion_default.yaml of the source tree, else of the installed ament share."""
    source = Path(__file__).resolve().parent.parent / "config" / "ak_motion_default.yaml"
    if source.is_file():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory("nao_evo")) / "config" / "ak_motion_default.yaml"
    except (ImportError, LookupError, OSError, ValueError):
        raise FileNotFoundError(f"ak_motion_default.yaml not found at {source}") from None


def load_genome(path: str | Path | None = None) -> dict[str, float | int]:
    """All 36 loci from a params file with the layout ak_motion: ros__parameters: {locus: value}."""
    return read_params(path if path else default_config_path())


def default_genome() -> dict[str, float | int]:
    return load_genome()
