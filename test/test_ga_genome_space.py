import numpy as np
import pytest

from ak_motion.loci import LOCI, NAMES
from nao_evo.genome_space import GenomeSpace, GenomeSpaceError


def test_table_space_has_the_36_loci_with_their_bounds():
    space = GenomeSpace.from_table()
    assert space.size == 36 and space.names == NAMES
    assert space.is_int.tolist() == [locus.is_int for locus in LOCI]
    assert space.names[35] == "SampleRate" and space.is_int[35]
    assert space.low[7] == -15.0 and space.high[7] == 0.0


def test_built_from_describe_parameters_tuples_equals_the_table_space():
    tuples = [(locus.name, locus.low, locus.high, locus.is_int) for locus in LOCI]
    assert GenomeSpace(tuples) == GenomeSpace.from_table()
    assert GenomeSpace(GenomeSpace.from_table().to_records()) == GenomeSpace.from_table()


def test_samples_lie_in_bounds_cover_the_range_and_integers_stay_integers():
    space = GenomeSpace.from_table()
    rng = np.random.default_rng(3)
    samples = np.array([space.sample(rng) for _ in range(2000)])
    assert np.all(samples >= space.low) and np.all(samples <= space.high)
    span_covered = (samples.max(axis=0) - samples.min(axis=0)) / space.span
    assert np.all(span_covered > 0.95)
    sample_rate = samples[:, 35]
    assert np.all(sample_rate == np.round(sample_rate))
    assert set(sample_rate.astype(int)) == set(range(18, 28))  # both ends inclusive


def test_sampling_is_deterministic_from_the_seed():
    space = GenomeSpace.from_table()
    a = space.sample(np.random.default_rng(5))
    b = space.sample(np.random.default_rng(5))
    c = space.sample(np.random.default_rng(6))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_dict_vector_round_trip_is_exact_and_types_follow_the_locus():
    space = GenomeSpace.from_table()
    vector = space.sample(np.random.default_rng(1))
    values = space.to_dict(vector)
    assert list(values) == list(NAMES)
    assert isinstance(values["SampleRate"], int) and isinstance(values["MaxStepLength"], float)
    assert np.array_equal(space.to_vector(values), vector)


def test_validation_names_the_locus_and_its_range():
    space = GenomeSpace.from_table()
    good = space.to_dict(space.sample(np.random.default_rng(2)))
    with pytest.raises(GenomeSpaceError, match=r"MaxStepLength must be in \[0.001, 0.09\]"):
        space.to_vector({**good, "MaxStepLength": 0.5})
    with pytest.raises(GenomeSpaceError, match="SampleRate must be an integer"):
        space.to_vector({**good, "SampleRate": 20.5})
    with pytest.raises(GenomeSpaceError, match="lacks loci: zmpOffsetY"):
        space.to_vector({k: v for k, v in good.items() if k != "zmpOffsetY"})
    with pytest.raises(GenomeSpaceError, match="unknown loci: Bogus"):
        space.to_vector({**good, "Bogus": 1.0})
    with pytest.raises(GenomeSpaceError, match="pHipHeight must be a number"):
        space.to_vector({**good, "pHipHeight": "high"})
    with pytest.raises(GenomeSpaceError, match="must have 36 loci"):
        space.validate(np.zeros(35))


def test_bad_locus_definitions_are_rejected():
    with pytest.raises(GenomeSpaceError, match="low < high"):
        GenomeSpace([("a", 1.0, 1.0, False)])
    with pytest.raises(GenomeSpaceError, match="defined twice"):
        GenomeSpace([("a", 0.0, 1.0, False), ("a", 0.0, 2.0, False)])
    with pytest.raises(GenomeSpaceError, match="integer bounds"):
        GenomeSpace([("n", 0.5, 3.0, True)])
