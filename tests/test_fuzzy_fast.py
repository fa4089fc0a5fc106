"""The exact fast path against a dense reference on a 201 x 201 grid (the 1e-3 criterion)."""

import numpy as np
import pytest

from lynxlab import thesis
from lynxlab.fuzzy.fast import FastMamdani, pl_params
from lynxlab.fuzzy.flc import thesis_flc_system
from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

(ELO, EHI), (DLO, DHI), (ULO, UHI) = (thesis.FLC_UNIVERSES[k] for k in ("e", "de", "u"))
SPAN = UHI - ULO
# 201 x 201 over 1.25x the universes: out-of-range inputs and the no-fire regions included
EG = np.linspace(1.25 * ELO, 1.25 * EHI, 201)
DG = np.linspace(1.25 * DLO, 1.25 * DHI, 201)
E, D = np.meshgrid(EG, DG, indexing="ij")


def dense(system, E, D, chunk=201):
    out = np.empty(E.shape)
    for i in range(0, E.shape[0]):
        out[i] = system.evaluate(E[i], D[i])[0]
    return out


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_grid_against_dense_reference(implication):
    # reference: the dense-universe system at 8001 samples (dx = 0.04); its own error
    # is below 1e-4 of the span (checked against its 4001-sample version below)
    ref_sys = thesis_flc_system(implication=implication, resolution=8001)
    fast = FastMamdani(thesis_flc_system(implication=implication))
    u_fast = fast.evaluate(E, D)[0]
    u_ref = dense(ref_sys, E, D)
    err = np.abs(u_fast - u_ref).max() / SPAN
    assert err <= 1e-3
    # the grid really holds no-fire points and out-of-range points
    fires = ref_sys.fires(E, D)[..., 0]
    assert (~fires).sum() > 100
    assert (np.abs(E) > EHI).any() and (np.abs(D) > DHI).any()
    assert np.all(np.isfinite(u_fast))


def test_dense_reference_converges_to_fast():
    fast = FastMamdani(thesis_flc_system())
    rng = np.random.default_rng(5)
    e, d = rng.uniform(-200, 200, 400), rng.uniform(-125, 125, 400)
    u = fast.evaluate(e, d)[0]
    errs = [np.abs(thesis_flc_system(resolution=r).evaluate(e, d)[0] - u).max()
            for r in (501, 2001, 8001)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] / SPAN < 1e-4


def test_against_skfuzzy_sample():
    system = thesis_flc_system(resolution=2001)
    sk = to_skfuzzy(system.structure())
    rng = np.random.default_rng(7)
    idx = rng.choice(E.size, 100, replace=False)
    e, d = E.ravel()[idx], D.ravel()[idx]
    u_sk = sk.evaluate(e, d)[0]
    u_fast = FastMamdani(system).evaluate(e, d)[0]
    assert np.abs(u_sk - u_fast).max() / SPAN <= 1e-3


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_closed_form_equals_candidate_points(implication):
    s = thesis_flc_system(implication=implication)
    a = FastMamdani(s).evaluate(E, D)[0]
    b = FastMamdani(s, force_generic=True).evaluate(E, D)[0]
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_generic_path_for_overlapping_terms():
    s = thesis_flc_system(overlap=1.4, resolution=8001)
    f = FastMamdani(s)
    assert f._ruspini[0] is None and f._cells is None
    e, d = E[::10, ::10], D[::10, ::10]
    ref = dense(s, e, d)
    assert np.abs(f.evaluate(e, d)[0] - ref).max() / SPAN <= 1e-3


def test_rejects_what_it_cannot_do_exactly():
    # mean/smallest/largest of maximum are read off the terms' tops: each must meet the
    # universe (here a shoulder's top lies wholly past hi)
    out = Term("far", "trapmf", (HI - 0.5, HI + 0.5, HI + 1.0, HI + 2.0))
    for m in ("mom", "som", "lom"):
        with pytest.raises(ValueError, match="top"):
            FastMamdani(_system_for([out], "min", defuzz=m))
    FastMamdani(_system_for([out], "min", defuzz="bisector"))  # the bisector needs no top
    f = FastMamdani(thesis_flc_system())
    with pytest.raises(ValueError, match="NaN"):
        f.evaluate(np.nan, 0.0)


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_scalar_loop_equals_vectorised(implication):
    f = FastMamdani(thesis_flc_system(implication=implication))
    e, d = E.ravel()[::97], D.ravel()[::97]
    one = np.array([f.evaluate(e[i:i + 1], d[i:i + 1])[0][0] for i in range(e.size)])
    # the loop sums the intervals' pieces, the array path the same integrals as linear forms
    # over terms and pairs (FastMamdani._ruspini_weights): equal to rounding
    np.testing.assert_allclose(one, f.evaluate(e, d)[0], rtol=1e-14, atol=1e-12)
    with pytest.raises(ValueError, match="'de' contains NaN"):
        f.evaluate(0.0, np.nan)


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_eval2_kernel_equals_vectorised(implication):
    f = FastMamdani(thesis_flc_system(implication=implication))
    e, d = E.ravel()[::37], D.ravel()[::37]
    S = f.term_strengths(e, d)[0]
    ref = f._centroid(0, S)
    got = [f.eval2_fired(a, b) for a, b in zip(e.tolist(), d.tolist(), strict=True)]
    np.testing.assert_allclose([g[0] for g in got], ref, atol=1e-9)
    assert [g[1] for g in got] == (S.max(-1) > 0).tolist()
    with pytest.raises(ValueError, match="NaN"):
        f.eval2(np.nan, 0.0)


# -- the generic exact centroid, any piecewise-linear partition ------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from lynxlab.fuzzy import MamdaniSystem, Rule, Term, Variable  # noqa: E402
from lynxlab.fuzzy.defuzz import segment_moments  # noqa: E402

LO, HI = -2.0, 3.0  # the random output universe


@st.composite
def partitions(draw):
    """Random output terms (triangles and trapezoids, any overlap, corners past the
    universe allowed: shoulders) and one strength per term (some zero, some 1)."""
    n = draw(st.integers(1, 6))
    terms, strengths = [], []
    corner = st.floats(LO - 1.0, HI + 1.0, allow_nan=False)
    # strengths 0 or >= 0.05 and edges >= 0.1 wide: a kink between two samples costs the
    # trapezoid rule ~dx^2 * (slope change); steeper sets need a finer reference grid
    for k in range(n):
        c = sorted(draw(st.lists(corner, min_size=4, max_size=4)))
        # no jump inside the universe (a vertical edge): a sampled set smears a jump over
        # one sample, an O(dx) error no reference grid removes (test_vertical_edges_...)
        if c[1] - c[0] < 0.1 and c[1] > LO:
            c[0] = min(c[0], c[1] - 0.25)
        if c[3] - c[2] < 0.1 and c[2] < HI:
            c[3] = max(c[3], c[2] + 0.25)
        tri = draw(st.booleans())
        terms.append(Term(f"T{k}", "trimf", (c[0], c[1], c[3])) if tri
                     else Term(f"T{k}", "trapmf", tuple(c)))
        strengths.append(draw(st.sampled_from([0.0, 1.0]) | st.floats(0.05, 1.0)))
    return terms, strengths


@st.composite
def partitions2(draw):
    """A random partition and two rows of strengths for it (two columns of one call)."""
    terms, s1 = draw(partitions())
    s2 = draw(st.lists(st.sampled_from([0.0, 1.0]) | st.floats(0.05, 1.0),
                       min_size=len(terms), max_size=len(terms)))
    return terms, [s1, s2]


def _system_for(terms, implication, defuzz="centroid"):
    """A one-input system whose rule k concludes output term k (strengths set directly)."""
    inp = Variable("x", 0.0, 1.0, (Term("A", "trimf", (-1.0, 0.0, 2.0)),))
    out = Variable("u", LO, HI, tuple(terms), check_coverage=False)
    rules = [Rule(("A",), (t.name,)) for t in terms]
    return MamdaniSystem([inp], [out], rules, implication=implication, defuzz=defuzz)


def _pl_membership(term, x):
    """A trapezoid's membership on a big grid, written out (Term's own call checks its
    input, which costs more than the sum here); equal to it on a small grid (asserted)."""
    p = term.params
    a, b, c, d = (p[0], p[1], p[1], p[2]) if term.shape == "trimf" else p
    rise = (x - a) / (b - a) if b > a else np.where(x >= a, 1.0, 0.0)
    fall = (d - x) / (d - c) if d > c else np.where(x <= d, 1.0, 0.0)
    mu = np.clip(np.minimum(rise, fall), 0.0, 1.0)
    small = x[:: x.size // 997]
    np.testing.assert_allclose(mu[:: x.size // 997], term(small), atol=1e-12)
    return mu


def _dense_set(terms, strengths, implication, n=1_000_001):
    """The aggregated set sampled at ``n`` points: ``(x, memberships)``."""
    x = np.linspace(LO, HI, n)
    agg = np.zeros(n)
    for t, s in zip(terms, strengths, strict=True):
        if s == 0.0:
            continue
        mu = t(x) if x.size < 1000 else _pl_membership(t, x)
        agg = np.maximum(agg, np.minimum(s, mu) if implication == "min" else s * mu)
    return x, agg


def _dense_centroid(terms, strengths, implication, n=1_000_001):
    """The centroid of the aggregated set sampled at ``n`` points (the reference)."""
    area, moment = segment_moments(*_dense_set(terms, strengths, implication, n))
    A = area.sum()
    return float(moment.sum() / A) if A > 0 else None


@pytest.mark.parametrize("implication", ["min", "prod"])
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=partitions2())
def test_generic_centroid_is_exact_for_random_partitions(implication, p):
    terms, rows = p
    f = FastMamdani(_system_for(terms, implication))
    S = np.array(rows)
    generic = f._centroid_generic(0, S)  # both rows at once: the vectorised interval path
    span = HI - LO
    for strengths, gen in zip(rows, generic, strict=True):
        small = f._centroid(0, np.array([strengths]))[0]  # one point: the plain-Python path
        ref = _dense_centroid(terms, strengths, implication)
        if ref is None:  # nothing fired (or the fired terms lie outside the universe)
            assert small == gen == f.system.no_fire[0]
        else:
            assert abs(small - ref) <= 1e-9 * span, (small, ref)
            assert abs(gen - ref) <= 1e-9 * span, (gen, ref)
            assert abs(small - gen) <= 1e-12 * span, (small, gen)


@pytest.mark.parametrize("implication", ["min", "prod"])
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=partitions2())
def test_bisector_and_maximum_are_exact_for_random_partitions(implication, p):
    from lynxlab.fuzzy import defuzz as dz

    terms, rows = p
    span = HI - LO
    S = np.array(rows)
    dx = span / 1_000_000
    dense = [_dense_set(terms, strengths, implication) for strengths in rows]
    for method in ("bisector", "mom", "som", "lom"):
        try:
            f = FastMamdani(_system_for(terms, implication, defuzz=method))
        except ValueError as err:  # a top outside the universe: refused, said so
            assert method != "bisector" and "top" in str(err)
            continue
        got = f._centroid(0, S)
        for strengths, g, (x, agg) in zip(rows, got, dense, strict=True):
            if not (agg > 0).any():
                assert g == f.system.no_fire[0]
                continue
            ref = float(getattr(dz, method)(x, agg))
            if method == "bisector":  # the sampled set's kinks cost O(dx^2) of area
                assert abs(g - ref) <= 1e-8 * span, (g, ref)
                continue
            # the exact maximum is read off the tops of the strongest terms; the samples
            # find it only where each such top spans samples (a top of one point -- a
            # triangle at strength 1, or under Larsen -- is hit by no sample or by chance)
            top = max(strengths)
            spans = []
            for t, sv in zip(terms, strengths, strict=True):
                if sv == top:
                    a, b, c, d = pl_params(t)
                    lo, hi = (a + top * (b - a), d - top * (d - c)) if implication == "min" \
                        else (b, c)
                    spans.append(min(hi, HI) - max(lo, LO))
            if min(spans) >= 3 * dx:
                assert abs(g - ref) <= 2 * dx, (method, g, ref)


@pytest.mark.parametrize("implication", ["min", "prod"])
@pytest.mark.parametrize("overlap", [0.7, 1.3, 2.2])
def test_few_points_path_equals_many_points_path(implication, overlap):
    # the path of a simulation step (a few points, plain Python) against the array path
    f = FastMamdani(thesis_flc_system(overlap=overlap, implication=implication))
    assert f._cells is None and f._ruspini[0] is None
    rng = np.random.default_rng(3)
    e, d = rng.uniform(1.2 * ELO, 1.2 * EHI, 120), rng.uniform(1.2 * DLO, 1.2 * DHI, 120)
    S = f.term_strengths(e, d)[0]
    assert e.size > FastMamdani.SCALAR_MAX  # the array path
    one = np.concatenate([f.term_strengths(e[i:i + 1], d[i:i + 1])[0] for i in range(e.size)])
    np.testing.assert_array_equal(one, S)
    u_one = np.array([f.evaluate(e[i:i + 1], d[i:i + 1])[0][0] for i in range(e.size)])
    np.testing.assert_allclose(u_one, f.evaluate(e, d)[0], rtol=0, atol=1e-12 * SPAN)
    with pytest.raises(ValueError, match="'e' contains NaN"):
        f.term_strengths(np.array([np.nan]), np.array([0.0]))


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_vertical_edges_inside_the_universe(implication):
    # a right triangle (vertical rise at 0) and a trapezoid with a vertical fall at 0.5;
    # the old candidate-point path bridged each jump with one sloped trapezoid (e.g.
    # -0.459 instead of 0.178 for the right triangle alone at strength 0.7)
    tri = Term("R", "trapmf", (0.0, 0.0, 0.0, 0.5))
    trap = Term("F", "trapmf", (-0.5, 0.0, 0.5, 0.5))
    s = 0.7
    f = FastMamdani(_system_for([tri], implication))
    # closed form: min -> a trapezoid 0..0.15 at 0.7 then the line to (0.5, 0); prod -> a
    # triangle (0, 0.7), (0.5, 0): centroid 0.5 / 3
    if implication == "min":
        x1 = 0.5 * (1 - s)
        area = s * x1 + 0.5 * s * (0.5 - x1)
        moment = s * x1 ** 2 / 2 + 0.5 * s * (0.5 - x1) * (x1 + (0.5 - x1) / 3)
        exact = moment / area
    else:
        exact = 0.5 / 3
    for path in (f._centroid, f._centroid_generic):
        assert path(0, np.array([[s]]))[0] == pytest.approx(exact, abs=1e-12)
    # both terms: the two paths agree and the dense reference is within its O(dx)
    f2 = FastMamdani(_system_for([tri, trap], implication))
    S = np.array([[s, 0.4]])
    a, b = f2._centroid(0, S)[0], f2._centroid_generic(0, S)[0]
    assert a == pytest.approx(b, abs=1e-12)
    assert abs(a - _dense_centroid([tri, trap], [s, 0.4], implication)) < 1e-5


@pytest.mark.parametrize("overlap", [0.5, 1.0, 1.3, 2.5])
def test_dense_system_memberships_equal_its_terms_bit_for_bit(overlap):
    # MamdaniSystem fuzzifies triangle/trapezoid inputs with one array expression; it must
    # give trimf/trapmf's numbers exactly (vertices, feet, edges and between)
    s = thesis_flc_system(overlap=overlap)
    assert all(pl is not None for pl in s._pl_inputs)
    for v, x in zip(s.inputs, (EG, DG), strict=True):
        pts = np.clip(np.concatenate([x, np.linspace(v.lo, v.hi, 20001),
                                      [p for t in v.terms for p in t.params]]), v.lo, v.hi)
        got = s.memberships(*[pts if w is v else np.zeros_like(pts) for w in s.inputs])
        i = s.inputs.index(v)
        np.testing.assert_array_equal(got[i], v.fuzzify(pts))


@pytest.mark.parametrize("method", ["bisector", "mom", "som", "lom"])
@pytest.mark.parametrize("implication", ["min", "prod"])
@pytest.mark.parametrize("overlap", [1.0, 1.3])
def test_other_defuzzifiers_one_point_and_many_agree(method, implication, overlap):
    # the step path (plain Python: centroid_exact's pieces, the tops) against the array path
    # (_Intervals), and both against the dense system to about one of its samples
    f = FastMamdani(thesis_flc_system(overlap=overlap, implication=implication, defuzz=method))
    rng = np.random.default_rng(4)
    e, d = rng.uniform(1.1 * ELO, 1.1 * EHI, 60), rng.uniform(1.1 * DLO, 1.1 * DHI, 60)
    many = f.evaluate(e, d)[0]
    one = np.array([f.evaluate(e[i:i + 1], d[i:i + 1])[0][0] for i in range(e.size)])
    np.testing.assert_allclose(one, many, rtol=0, atol=1e-12 * SPAN)
    dense = thesis_flc_system(overlap=overlap, implication=implication, defuzz=method,
                              resolution=32001).evaluate(e, d)[0]
    assert np.abs(many - dense).max() <= 2 * SPAN / 32000


#: Trapezoid corners of 1-6 output terms: repeated corners (vertical edges) anywhere,
#: shoulders and any overlap (the partitions of the _Overlaps tests)
_PARTITIONS = st.lists(st.lists(st.sampled_from([-2.5, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0,
                                                 3.0, 3.5]) | st.floats(-2.5, 3.5),
                                min_size=4, max_size=4), min_size=1, max_size=6)


@settings(max_examples=60, deadline=None)
@given(corners=_PARTITIONS,
       data=st.data())
def test_inclusion_exclusion_equals_the_envelope_walk(corners, data):
    # the one-point Mamdani centroid (_Overlaps: layer-cake tables per overlapping set of
    # terms) against centroid_exact (the envelope walked piece by piece), on partitions
    # with vertical edges anywhere (repeated corners), shoulders and any overlap
    from lynxlab.fuzzy.fast import _Overlaps

    terms, S = _terms_and_strengths(corners, data)
    f = FastMamdani(_system_for(terms, "min"))
    ov = _Overlaps(f.outs[0])
    assert ov.ok
    walk = FastMamdani.centroid_exact([pl_params(t) for t in terms], S, LO, HI, True, -7.0)
    assert ov.centroid(S, -7.0) == pytest.approx(walk, abs=1e-10 * (HI - LO))


def _terms_and_strengths(corners, data):
    terms = [Term(f"T{k}", "trapmf", tuple(sorted(c))) for k, c in enumerate(corners)]
    # normal floats only: a subnormal strength (5e-324) underflows every area to zero and
    # neither path means anything there (found: -7.0 against -1.0 for a term clipped at
    # 5e-324; a membership that small is an input within 1e-308 of a term's foot)
    S = data.draw(st.lists(st.sampled_from([0.0, 1.0])
                           | st.floats(0.0, 1.0, allow_subnormal=False),
                           min_size=len(terms), max_size=len(terms)))
    return terms, S


@settings(max_examples=60, deadline=None)
@given(corners=_PARTITIONS,
       data=st.data())
def test_the_bisector_that_stops_at_the_tables_half_is_the_full_scan(corners, data):
    # an FLC step with the bisector (min implication) takes the set's area from the
    # layer-cake tables and sums the pieces only until half of it (centroid_exact's
    # total_area): the full scan's point to rounding, on the partitions above
    from lynxlab.fuzzy.fast import _Overlaps

    terms, S = _terms_and_strengths(corners, data)
    ov = _Overlaps(FastMamdani(_system_for(terms, "min")).outs[0])
    params = [pl_params(t) for t in terms]
    full = FastMamdani.centroid_exact(params, S, LO, HI, True, -7.0, True)
    stopped = FastMamdani.centroid_exact(params, S, LO, HI, True, -7.0, True, ov.area(S))
    assert stopped == pytest.approx(full, abs=1e-10 * (HI - LO))
    assert ov.area(S) == pytest.approx(ov._sums(S, True)[0], abs=0)  # the same first sum


@pytest.mark.parametrize("overlap", [0.7, 1.3, 2.2])
def test_many_points_mamdani_centroid_is_the_one_point_centroid_bit_for_bit(overlap):
    # a surface (many points) and a simulation step (one point) read the same layer-cake
    # tables (_Overlaps.centroid_rows / .centroid): the same numbers to the last bit, and
    # the interval path (_centroid_generic) to rounding
    f = FastMamdani(thesis_flc_system(overlap=overlap))
    rng = np.random.default_rng(5)
    e, d = rng.uniform(1.2 * ELO, 1.2 * EHI, 300), rng.uniform(1.2 * DLO, 1.2 * DHI, 300)
    many = f.evaluate(e, d)[0]
    one = np.array([f.eval_point_fired(a, b)[0][0] for a, b in zip(e, d, strict=True)])
    np.testing.assert_array_equal(many, one)
    S = f.term_strengths(e, d)[0]
    np.testing.assert_allclose(many, f._centroid_generic(0, S), rtol=0, atol=1e-12 * SPAN)


@settings(max_examples=40, deadline=None)
@given(corners=_PARTITIONS,
       data=st.data())
def test_inclusion_exclusion_rows_equal_one_point_bit_for_bit(corners, data):
    # _Overlaps.centroid_rows (every row at once) against .centroid (one row), on the
    # partitions of the test above: vertical edges, shoulders, any overlap, zero strengths
    from lynxlab.fuzzy.fast import _Overlaps

    terms = [Term(f"T{k}", "trapmf", tuple(sorted(c))) for k, c in enumerate(corners)]
    rows = data.draw(st.lists(st.lists(st.sampled_from([0.0, 1.0])
                                       | st.floats(0.0, 1.0, allow_subnormal=False),
                                       min_size=len(terms), max_size=len(terms)),
                              min_size=1, max_size=12))
    ov = _Overlaps(FastMamdani(_system_for(terms, "min")).outs[0])
    assert ov.ok
    got = ov.centroid_rows(np.array(rows), -7.0)
    np.testing.assert_array_equal(got, [ov.centroid(r, -7.0) for r in rows])


def test_shared_layer_cake_tables_equal_fresh_ones_and_are_read_only():
    # _overlaps_cached shares one _Overlaps per output partition between systems: the same
    # numbers as tables made afresh, and nothing in it a caller can change in place
    from lynxlab.fuzzy.fast import _Overlaps, _overlaps_cached

    f = FastMamdani(thesis_flc_system(overlap=1.3))
    g = FastMamdani(thesis_flc_system(overlap=1.3))
    shared = f._overlaps_of(0)
    assert g._overlaps_of(0) is shared and _overlaps_cached.cache_info().hits >= 1
    fresh = _Overlaps(f.outs[0])
    rng = np.random.default_rng(6)
    S = rng.uniform(0.0, 1.0, (50, 7)) * (rng.uniform(size=(50, 7)) < 0.5)
    np.testing.assert_array_equal(shared.centroid_rows(S, 0.0), fresh.centroid_rows(S, 0.0))
    assert [shared.centroid(r, 0.0) for r in S.tolist()] == \
        [fresh.centroid(r, 0.0) for r in S.tolist()]
    assert isinstance(shared.by_first, tuple)
    for sets in shared._arrays:
        for rest, _, tables, _ in sets:
            assert isinstance(rest, tuple)
            for v in tables:
                with pytest.raises(ValueError, match="read-only"):
                    v[0] = 1.0
