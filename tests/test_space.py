import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from ga import RTABMAP, Gene, ParameterSpace, make_children, mutate_one_gene


def test_rtabmap_preset_is_the_thesis_space():
    genes = {g.name: g for g in ParameterSpace.preset("rtabmap").genes}
    assert genes["Mem/RehearsalSimilarity"].model_dump() == {
        "name": "Mem/RehearsalSimilarity",
        "kind": "float",
        "low": 0.0,
        "high": 1.0,
        "default": 0.3,
    }
    assert (genes["Kp/MaxDepth"].low, genes["Kp/MaxDepth"].high, genes["Kp/MaxDepth"].default) == (0, 10, 4)
    assert genes["Vis/MinInliers"].kind == "int"
    assert RTABMAP.defaults() == {"Mem/RehearsalSimilarity": 0.3, "Kp/MaxDepth": 4.0, "Vis/MinInliers": 15}


def test_another_package_is_expressible_as_data():
    space = ParameterSpace.model_validate(
        {
            "genes": [
                {"name": "particles", "kind": "int", "low": 5, "high": 80, "default": 30},
                {"name": "linearUpdate", "low": 0.1, "high": 2.0, "default": 1.0},
            ]
        }
    )
    assert space.validate_params({"particles": 12, "linearUpdate": 0.5}) == {"particles": 12, "linearUpdate": 0.5}


@pytest.mark.parametrize(
    ("gene", "message"),
    [
        ({"name": "a", "low": 2, "high": 1, "default": 1}, "must not exceed"),
        ({"name": "a", "low": 0, "high": 1, "default": 3}, "outside"),
        ({"name": "a", "kind": "int", "low": 0.5, "high": 3, "default": 1}, "whole number"),
    ],
)
def test_bad_genes_are_clear_errors(gene, message):
    with pytest.raises(ValidationError, match=message):
        Gene.model_validate(gene)


def test_duplicate_names_and_bad_params_are_rejected():
    with pytest.raises(ValidationError, match="repeated: a"):
        ParameterSpace(genes=[Gene(name="a", low=0, high=1, default=0), Gene(name="a", low=0, high=1, default=0)])
    with pytest.raises(ValueError, match="Kp/MaxDepth"):
        RTABMAP.validate_params({**RTABMAP.defaults(), "Kp/MaxDepth": 11})
    with pytest.raises(ValueError, match="unknown parameter"):
        RTABMAP.validate_params({**RTABMAP.defaults(), "Foo": 1})
    with pytest.raises(ValueError, match="whole number"):
        RTABMAP.validate_params({**RTABMAP.defaults(), "Vis/MinInliers": 12.5})


@given(st.integers(0, 2**32 - 1))
def test_mutation_stays_in_bounds_and_changes_exactly_one_gene(seed):
    rng = np.random.default_rng(seed)
    parent = RTABMAP.sample(rng)
    child = mutate_one_gene(parent, RTABMAP, rng)
    RTABMAP.validate_params(child)
    assert sum(child[n] != parent[n] for n in RTABMAP.names) == 1
    assert isinstance(child["Vis/MinInliers"], int)


def test_mutation_draws_each_gene_and_int_values_uniformly():
    rng = np.random.default_rng(0)
    parent = RTABMAP.defaults()
    changed = {n: 0 for n in RTABMAP.names}
    inliers = []
    for _ in range(6000):
        child = mutate_one_gene(parent, RTABMAP, rng)
        (name,) = [n for n in RTABMAP.names if child[n] != parent[n]]
        changed[name] += 1
        if name == "Vis/MinInliers":
            inliers.append(child[name])
    assert all(1700 < c < 2300 for c in changed.values())
    values, counts = np.unique(inliers, return_counts=True)
    assert values.tolist() == [10, 11, 12, 13, 14, 16, 17, 18, 19, 20]  # the ends included, 15 excluded
    assert counts.min() > 0.6 * counts.max()


def test_crossover_is_off_by_default_and_mixes_when_on():
    rng = np.random.default_rng(1)
    parents = [RTABMAP.sample(rng) for _ in range(20)]
    for parent, child in zip(parents, make_children(parents, RTABMAP, np.random.default_rng(2)), strict=True):
        assert sum(child[n] != parent[n] for n in RTABMAP.names) == 1
    crossed = make_children(parents, RTABMAP, np.random.default_rng(2), crossover_rate=1.0)
    assert any(sum(c[n] != p[n] for n in RTABMAP.names) > 1 for p, c in zip(parents, crossed, strict=True))


@pytest.mark.parametrize(
    "name", ["-help", "--Kp/MaxDepth", "Kp/MaxDepth --x", "a b", "Kp//X", "../etc", "Kp/", "1abc", "x" * 65, ""]
)
def test_a_gene_name_can_never_become_an_option(name):
    """Names reach `rtabmap-reprocess --Name value` and command templates: only RTAB-Map's Group/Name shape."""
    with pytest.raises(ValidationError, match="name"):
        Gene.model_validate({"name": name, "low": 0, "high": 1, "default": 0})


@pytest.mark.parametrize("name", ["Kp/MaxDepth", "particles", "RGBD/ProximityMaxPaths", "Grid/3D"])
def test_real_parameter_names_are_accepted(name):
    assert Gene.model_validate({"name": name, "low": 0, "high": 1, "default": 0}).name == name


def test_every_parameter_of_real_rtabmap_is_a_valid_gene_name():
    """The pattern must refuse options, never a real name: all of 0.23.8's table (613 names) where installed."""
    import re

    from ga.space import GENE_NAME_PATTERN
    from slam_runner.backends.rtabmap.locate import find_rtabmap
    from slam_runner.backends.rtabmap.params import known_parameters

    install = find_rtabmap()
    if install is None:
        pytest.skip("RTAB-Map is not installed here (mogaslam rtabmap install)")
    names = known_parameters(install)
    assert len(names) > 500
    assert [n for n in names if not re.fullmatch(GENE_NAME_PATTERN, n) or len(n) > 64] == []
