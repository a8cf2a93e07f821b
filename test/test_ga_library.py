import numpy as np
import pytest
import yaml

from nao_evo.library import LibraryError, entry_path, parse_entry, read_entry, write_entry
from nao_evo.run_config import RunConfig
from nao_evo.run_db import RunDB
from nao_evo.run_evolution import publish_best, run_evolution
from test_ga_synthetic import SPACE, evaluate_all


def genome(seed=0):
    genome = SPACE.to_dict(SPACE.sample(np.random.default_rng(seed)))
    genome["MaxStepHeight"] = 1e-3 + 1e-17  # a float repr without '.' would read back as a string
    genome["zmpOffsetX"] = 0.05
    return genome


def test_an_entry_round_trips_exactly_as_an_ak_motion_params_file(tmp_path):
    values = genome()
    path = write_entry(tmp_path / "lib", "carpet", "walk_left", values, run_id="abc123", fitness=12.5)
    assert path == tmp_path / "lib" / "carpet" / "walk_left.yaml" == entry_path(tmp_path / "lib", "carpet",
                                                                                  "walk_left")
    assert read_entry(path) == values and isinstance(read_entry(path)["SampleRate"], int)
    text = path.read_text()
    assert text.startswith("# nao_evo material library entry")
    assert "# run_id: abc123" in text and "# fitness: 12.5" in text and "# floor: carpet" in text
    document = yaml.safe_load(text)
    assert list(document) == ["ak_motion"] and len(document["ak_motion"]["ros__parameters"]) == 36
    assert list(path.parent.iterdir()) == [path]  # the temporary file was renamed, none left over


def test_rewriting_an_entry_replaces_it(tmp_path):
    write_entry(tmp_path, "tiles", "turn_left", genome(1), "r1", 30.0)
    path = write_entry(tmp_path, "tiles", "turn_left", genome(2), "r2", 20.0)
    assert read_entry(path) == genome(2) and "# run_id: r2" in path.read_text()


def test_malformed_entries_raise_errors_naming_the_problem(tmp_path):
    good = write_entry(tmp_path, "carpet", "walk_forward", genome(), "r", 1.0).read_text()
    with pytest.raises(LibraryError, match="not valid YAML"):
        parse_entry("ak_motion: [unclosed")
    with pytest.raises(LibraryError, match="top-level 'ak_motion' key"):
        parse_entry("walker:\n  ros__parameters: {}\n")
    with pytest.raises(LibraryError, match="ros__parameters:' mapping"):
        parse_entry("ak_motion:\n  parameters: {}\n")
    with pytest.raises(LibraryError, match="genome lacks loci: SampleRate"):
        parse_entry("\n".join(l for l in good.splitlines() if "SampleRate" not in l))
    with pytest.raises(LibraryError, match=r"MaxStepLength must be in \[0.001, 0.09\]"):
        parse_entry(good.replace("MaxStepLength: ", "MaxStepLength: 7.0 #"))
    with pytest.raises(LibraryError, match="pArmsEnable must be a number"):
        parse_entry(good.replace("pArmsEnable: ", "pArmsEnable: yes #"))
    with pytest.raises(LibraryError, match="unknown parameters: Speed"):
        parse_entry(good + "    Speed: 1.0\n")
    with pytest.raises(LibraryError, match="cannot read params file"):
        read_entry(tmp_path / "nothing.yaml")


def test_bad_names_and_genomes_are_refused_before_writing(tmp_path):
    with pytest.raises(LibraryError, match="floor must be a name"):
        write_entry(tmp_path, "../up", "walk_forward", genome(), "r", 1.0)
    with pytest.raises(ValueError, match="valid controllers"):
        write_entry(tmp_path, "carpet", "run_fast", genome(), "r", 1.0)
    with pytest.raises(LibraryError, match="SampleRate must be an integer"):
        write_entry(tmp_path, "carpet", "walk_forward", {**genome(), "SampleRate": 19.5}, "r", 1.0)
    assert not any(tmp_path.iterdir())


def test_the_best_of_a_run_is_published_to_the_library(tmp_path):
    config = RunConfig.create("quick", "walk_right", "carpet", 3, genome_space=SPACE)
    with RunDB.open(tmp_path / "run.sqlite", config) as db:
        result = run_evolution(config, evaluate_all, db=db)
        path = publish_best(db, tmp_path / "lib")
        run_id = db.run_id
    assert path == tmp_path / "lib" / "carpet" / "walk_right.yaml"
    assert read_entry(path) == SPACE.to_dict(result.best.genome)
    assert f"# run_id: {run_id}" in path.read_text()
