import math

import numpy as np
import pytest

from nao_evo.genome_space import GenomeSpace
from nao_evo.operators import (mutate, parameterized_uniform_crossover, select_best, select_parents,
                               tournament_selection, truncation_selection)

SPACE = GenomeSpace.from_table()


def _frequencies(picks, n):
    return np.bincount(picks, minlength=n) / len(picks)


def test_tournament_win_rates_match_the_order_statistics_of_its_size():
    n, size, draws = 10, 3, 20000
    fitness = np.arange(n, dtype=float)[::-1]  # index 9 is the best
    rng = np.random.default_rng(0)
    freq = _frequencies([tournament_selection(fitness, rng, size) for _ in range(draws)], n)
    rank = (n - 1) - np.arange(n)  # 0 = best
    expected = ((n - rank) ** size - (n - rank - 1) ** size) / n ** size
    assert np.max(np.abs(freq - expected)) < 0.015
    assert freq[9] > 0.25 and freq[0] < 0.01  # 0.271 and 0.001 expected


def test_larger_tournaments_press_harder_and_size_one_is_uniform():
    fitness = np.linspace(1.0, 2.0, 8)  # index 0 is the best
    best_rate = {}
    for size in (1, 2, 5):
        rng = np.random.default_rng(size)
        picks = [tournament_selection(fitness, rng, size) for _ in range(8000)]
        best_rate[size] = np.mean(np.array(picks) == 0)
    assert abs(best_rate[1] - 1 / 8) < 0.02
    assert best_rate[1] < best_rate[2] < best_rate[5]
    assert abs(best_rate[5] - (1 - (7 / 8) ** 5)) < 0.02


def test_truncation_draws_uniformly_from_the_best_share_only():
    fitness = np.array([5.0, 1.0, 4.0, 2.0, 3.0, 6.0, 0.5, 7.0])
    rng = np.random.default_rng(1)
    picks = np.array([truncation_selection(fitness, rng, 0.5) for _ in range(8000)])
    assert set(picks) == {6, 1, 3, 4}  # the 4 lowest fitnesses
    freq = _frequencies(picks, 8)[[6, 1, 3, 4]]
    assert np.max(np.abs(freq - 0.25)) < 0.02
    assert set(truncation_selection(fitness, rng, 0.01) for _ in range(50)) == {6}


def test_select_parents_is_tournament_then_truncation_from_one_stream():
    fitness = np.random.default_rng(9).random(15)
    a, b = np.random.default_rng(4), np.random.default_rng(4)
    for _ in range(50):
        f, m = select_parents(fitness, a, 3, 0.5)
        assert f == tournament_selection(fitness, b, 3)
        assert m == truncation_selection(fitness, b, 0.5)


def test_crossover_swaps_each_locus_with_the_swap_probability():
    rng = np.random.default_rng(2)
    father, mother = np.zeros(36), np.ones(36)
    swapped = []
    for _ in range(2000):
        c1, c2 = parameterized_uniform_crossover(father, mother, rng, 0.3)
        assert np.array_equal(c1 + c2, np.ones(36))  # every locus comes from exactly one parent
        swapped.append(c1)
    fraction = np.mean(swapped)
    assert abs(fraction - 0.3) < 0.01  # 72000 Bernoulli(0.3) draws: sd 0.0017


def test_crossover_accepts_one_probability_per_locus():
    rng = np.random.default_rng(3)
    probabilities = np.tile([0.0, 1.0], 18)
    c1, c2 = parameterized_uniform_crossover(np.zeros(36), np.ones(36), rng, probabilities)
    assert np.array_equal(c1, probabilities) and np.array_equal(c2, 1 - probabilities)
    with pytest.raises(ValueError, match="swap_probability must lie in"):
        parameterized_uniform_crossover(np.zeros(36), np.ones(36), rng, 1.5)
    with pytest.raises(ValueError, match="one value per locus"):
        parameterized_uniform_crossover(np.zeros(36), np.ones(36), rng, [0.5, 0.5])


def test_mutation_stays_in_the_phi_neighbourhood_and_the_bounds():
    rng = np.random.default_rng(4)
    phi = 0.1
    parents = [SPACE.sample(rng) for _ in range(300)]
    continuous = ~SPACE.is_int
    for parent in parents:
        child = mutate(parent, SPACE, rng, 1.0, phi)
        assert np.all(child >= SPACE.low) and np.all(child <= SPACE.high)
        step = np.abs(child - parent)
        assert np.all(step[continuous] <= phi * SPACE.span[continuous] + 1e-12)
        assert np.all(step[continuous] > 0)  # p_l = 1: every continuous locus moved
        assert child[35] == round(child[35]) and step[35] <= 1  # SampleRate: integer step in [-1, 1]


def test_mutation_draws_uniformly_in_the_neighbourhood():
    rng = np.random.default_rng(5)
    middle = (SPACE.low + SPACE.high) / 2
    middle[35] = 22.0
    children = np.array([mutate(middle, SPACE, rng, 1.0, 0.1) for _ in range(4000)])
    relative = (children[:, 0] - middle[0]) / (0.1 * SPACE.span[0])  # uniform on [-1, 1]
    assert abs(np.mean(relative)) < 0.05 and abs(np.var(relative) - 1 / 3) < 0.03
    counts = {v: np.mean(children[:, 35] == v) for v in (21.0, 22.0, 23.0)}
    assert sum(counts.values()) == 1.0 and all(abs(c - 1 / 3) < 0.03 for c in counts.values())


def test_mutation_clips_at_the_bounds():
    rng = np.random.default_rng(6)
    at_low = SPACE.low.copy()
    children = np.array([mutate(at_low, SPACE, rng, 1.0, 0.1) for _ in range(400)])
    assert np.all(children >= SPACE.low)
    assert 0.35 < np.mean(children[:, 0] == SPACE.low[0]) < 0.65  # half the draws land below: clipped
    assert set(children[:, 35]) == {18.0, 19.0}


def test_mutation_respects_the_per_locus_probability():
    rng = np.random.default_rng(7)
    parent = (SPACE.low + SPACE.high) / 2
    parent[35] = 22.0
    changed = np.array([mutate(parent, SPACE, rng, 0.25, 0.1) != parent for _ in range(2000)])
    continuous = ~SPACE.is_int
    assert abs(changed[:, continuous].mean() - 0.25) < 0.01
    per_locus = np.r_[np.zeros(18), np.ones(18)]
    changed = mutate(parent, SPACE, rng, per_locus, 0.1) != parent
    assert not changed[:18].any() and changed[18:35].all()


def test_operators_are_deterministic_from_the_seed():
    def run(seed):
        rng = np.random.default_rng(seed)
        fitness = rng.random(15)
        f, m = select_parents(fitness, rng, 3, 0.5)
        a, b = SPACE.sample(rng), SPACE.sample(rng)
        c1, c2 = parameterized_uniform_crossover(a, b, rng, 0.5)
        return f, m, mutate(c1, SPACE, rng, 0.1, 0.1), c2

    first, again, other = run(8), run(8), run(9)
    assert first[:2] == again[:2] and all(np.array_equal(x, y) for x, y in zip(first[2:], again[2:]))
    assert not np.array_equal(first[2], other[2])


def test_select_best_keeps_the_lowest_and_ties_keep_the_earlier():
    fitness = [3.0, 1.0, 2.0, 1.0, 0.5]
    assert select_best(fitness, 3).tolist() == [4, 1, 3]
    assert select_best(fitness, 5).tolist() == [4, 1, 3, 2, 0]
    with pytest.raises(ValueError, match=r"mu must be an integer in \[1, 5\]"):
        select_best(fitness, 6)
    with pytest.raises(ValueError, match="finite"):
        select_best([1.0, math.nan], 1)


def test_bad_operator_parameters_raise_naming_the_parameter():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="tournament size"):
        tournament_selection([1.0, 2.0], rng, 0)
    with pytest.raises(ValueError, match="truncation share"):
        truncation_selection([1.0, 2.0], rng, 0.0)
    with pytest.raises(ValueError, match="phi must be in"):
        mutate(SPACE.low, SPACE, rng, 0.5, 0.0)
    with pytest.raises(ValueError, match="locus_probability"):
        mutate(SPACE.low, SPACE, rng, -0.1, 0.1)
