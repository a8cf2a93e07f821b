"""reusing_map: each distinct genome is evaluated once; clones get the same evaluation."""
from nao_evo.algorithm import Candidate
from nao_evo.evaluation_maps import genome_key, reusing_map
from nao_evo.fitness import FitnessSpec, TryResult, evaluate_tries

SPEC = FitnessSpec(timeout_s=20.0, worst_error=75.0, unit="cm")


def test_clones_are_evaluated_once_and_known_evaluations_are_reused():
    asked = []

    def inner(candidates):
        asked.extend(c.genome["a"] for c in candidates)
        return [evaluate_tries([TryResult(c.genome["a"], 1.0, False, False, True)], SPEC) for c in candidates]

    known = {}
    evaluate = reusing_map(inner, known)
    batch = [Candidate(1, i, {"a": v, "b": 2}) for i, v in enumerate([1.0, 2.0, 1.0, 3.0, 2.0])]
    first = evaluate(batch)
    assert asked == [1.0, 2.0, 3.0]                        # three distinct genomes, three evaluations
    assert [e.fitness for e in first] == [2.0, 3.0, 2.0, 4.0, 3.0]
    assert first[0] is first[2]
    evaluate([Candidate(2, 0, {"b": 2, "a": 3.0}), Candidate(2, 1, {"a": 4.0, "b": 2})])
    assert asked == [1.0, 2.0, 3.0, 4.0]                   # key order does not matter; 3.0 was known
    assert genome_key({"a": 1, "b": 2.0}) == genome_key({"b": 2, "a": 1.0})
