"""Floes that cannot float are refused, in both engines, under either forcing, in sweeps and in
the calibration: a floe sinks where its draft d = m / (ρ_w π R²) is not below its thickness (its
density not below the water's), and touches the bed where the water in the wave's trough, h − a,
is not deeper than d. Each refusal is one line naming the columns, the rows, the computed draft
or density against what was needed, and the fix."""

import math

import pandas as pd
import pytest

import floewarp
from floewarp.cli import main
from floewarp.chains import setup_chains

LAB_DRAFT = 1.2 / (1000 * math.pi * 0.2**2)  # m: the paper's disk, 9.55 mm


@pytest.mark.parametrize("forcing", ["slope", "potential"])
@pytest.mark.parametrize("inputs, words", [
    (dict(mass=5.0), ["columns 'mass', 'diameter' and 'thickness'", "sinks", "'dense'", "draft", "39.8 mm",
                      "thickness 15.0 mm", "2652.6 kg/m^3", "below 1.885 kg"]),
    (dict(ice_density=2650.0), ["columns 'ice_density' and 'thickness'", "sinks", "'dense'", "2650.0 kg/m^3",
                                "ice_density below 1000.0 kg/m^3"]),
    (dict(ice_density=1000.0), ["sinks", "'dense'", "not below its thickness 15.0 mm"]),
    (dict(depth=0.005), ["columns 'depth' and 'amplitude'", "no water under it", "'dense'", "-15.0 mm",
                         "draft 9.5 mm", "beyond 29.5 mm"]),
])
def test_a_two_disk_case_that_cannot_float_is_refused(forcing, inputs, words):
    """The issue's two examples, the paper's disk at 5 kg (2 650 kg/m³) and the default disk in 5
    mm of water, and ice at the water's density: refused before anything runs, under the slope
    and the potential forcing alike, naming the row of the bad case among good ones."""
    good = {"mass": 1.2, "ice_density": 636.0, "depth": 0.83}
    cases = pd.DataFrame([{"forcing": forcing, **{k: good[k] for k in inputs}}, {"forcing": forcing, **inputs}],
                         index=["good", "dense"])
    with pytest.raises(ValueError) as error:
        floewarp.simulate(cases)
    message = str(error.value)
    assert "\n" not in message and "'good'" not in message
    for word in words:
        assert word in message, (word, message)


def test_the_bed_margin_is_the_wave_trough():
    """The margin below the floe is the trough: with a 20 mm wave the default disk (draft 9.55 mm)
    needs more than 29.55 mm of water. At 29.5 mm it is refused; at 29.6 mm it runs; in still
    water (a = 0) 9.6 mm is enough."""
    def case(depth, amplitude=0.02):
        return pd.DataFrame({"depth": [depth], "amplitude": [amplitude], "duration": [1.0]})

    with pytest.raises(ValueError, match="no water under it"):
        floewarp.validate_cases(case(0.0295))
    floewarp.validate_cases(case(0.0296))
    floewarp.validate_cases(case(LAB_DRAFT + 1e-4, amplitude=0.0))
    with pytest.raises(ValueError, match="no water under it"):
        floewarp.validate_cases(case(LAB_DRAFT, amplitude=0.0))


@pytest.mark.parametrize("chain, floes, words", [
    (dict(ice_density=1050.0), None, ["chain columns 'ice_density' and 'thickness'", "sinks", "chain 'c', all 16 floes",
                                      "1050.0 kg/m^3", "ice_density below 1000.0 kg/m^3"]),
    (dict(floe_count=3), dict(position=[0.0, 0.5, 1.0], diameter=0.4, mass=[1.2, 5.0, 1.2]),
     ["floes table column 'mass'", "chain 'c', floe(s) [1]", "39.8 mm", "below 1.885 kg"]),
    (dict(depth=0.02, amplitude=0.015), None, ["columns 'depth' and 'amplitude'", "no water under it",
                                               "all 16 floes", "5.0 mm", "draft 9.5 mm"]),
    (dict(sea="jonswap", hs=1.5, tp=8.0, depth=1.6, diameter=2.0, thickness=0.5, ice_density=917.0), None,
     ["columns 'depth' and 'hs'", "no water under it", "100.0 mm", "draft 458.5 mm"]),
])
def test_a_chain_floe_that_cannot_float_is_refused(chain, floes, words):
    """Chains in their own units (ice_density, per-floe masses of a floes table, a JONSWAP sea
    whose deepest trough is taken as Hs): each refusal names the chain and its floes."""
    table = pd.DataFrame([chain], index=["c"])
    floe_table = None if floes is None else pd.DataFrame({"chain": "c", **floes})
    with pytest.raises(ValueError) as error:
        setup_chains(table, floe_table, 1e-3)
    for word in words:
        assert word in str(error.value), (word, str(error.value))


def test_chains_that_float_still_run():
    """A field chain of sea ice (917 kg/m³ in 1025 kg/m³ water) with Hs 1.5 m over 5 m of water
    floats and is set up: the check refuses only what cannot float."""
    setup_chains(pd.DataFrame([dict(sea="jonswap", hs=1.5, tp=8.0, depth=5.0, diameter=2.0, thickness=0.5,
                                    ice_density=917.0, water_density=1025.0)]), None, 1e-3)


@pytest.mark.parametrize("fixed, words", [("mass=5", ["sinks", "39.8 mm"]), ("depth=0.015", ["no water under it", "depth − amplitude = 5.0 mm"])])
def test_a_sweep_of_floes_that_cannot_float_writes_nothing(tmp_path, capsys, fixed, words):
    """`floewarp sweep` checks every case before it writes: a sinking disk, or a sweep whose
    largest amplitude leaves no water under the disks, is one line and exit 2, and no folder."""
    out = tmp_path / "sweep"
    code = main(["sweep", "--out", str(out), "--quiet", "--replicates", "1", "--axis", "a_over_s0=0.1:0.5:2",
                 "--axis", "wavelength_over_D=3:6:2", "--fixed", fixed])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    for word in words:
        assert word in err
    assert not out.exists()


def test_the_calibrated_inputs_of_a_sinking_disk_are_refused():
    """floewarp.calibrated fills a user's cases with posterior draws; a case that cannot float is
    refused there too, before any draw is made."""
    with pytest.raises(ValueError, match="sinks"):
        floewarp.calibrated(pd.DataFrame({"frequency": [1.0], "mass": [5.0]}), forcing="slope")
