"""The potential-flow hydrodynamic table of a floating disk, computed with capytaine (BEM).

For a floating disk of diameter D and draft d in water of depth h, linear potential flow gives,
at each wave frequency: the surge, heave and pitch excitation (Froude–Krylov plus diffraction),
the added mass and radiation damping of those three degrees of freedom with their couplings, the
free disk's RAOs, and the mean (second-order) drift force, from the far-field (Maruo) formula
with capytaine's Kochin functions and the finite-depth constants of
``disk_bodies.maruo_coefficients`` (capytaine 3.0.0's own are off in shallow water). This script solves them over a grid of kD × kh × d/D and
writes them dimensionless to a NetCDF file that floewarp ships (``floewarp/data/``), so that a
user without capytaine still has the potential forcing: at run time floewarp only interpolates
(``floewarp.hydrodynamics``).

    pip install ".[hydro]"
    python studies/hydrodynamic_table.py                     # the shipped table (~15 min on 2 cores)
    python studies/hydrodynamic_table.py --quick             # a 3 x 2 x 2 grid, to floewarp-output/

Mesh: the wetted hull (the bottom disk and the side wall up to the waterline) as a surface of
revolution, with radial nodes clustered at the rim (r = R sin(πs/2)) and wall nodes clustered at
the bottom corner (z = −d cos(πs/2)), where the flow around the sharp edge varies fastest, and a
lid on the waterplane that removes the irregular frequencies. On a uniform radial mesh the surge
damping of the lab disk misses the Haskind relation by 9-18 % at 1200-1700 panels; on the
clustered one by under 1 %. The table records its mesh, the change of every coefficient when the
mesh is refined (the thinnest and thickest drafts' lines of kD solved again on a finer mesh),
capytaine's version and the date.

Conventions (capytaine's): complex amplitudes q(t) = Re[q̂ e^{−iωt}], incident elevation
η = Re[a e^{i(kx − ωt)}] with a real, so that the phases are referred to the elevation at the
disk's centre; x points along the wave; pitch is the rotation about +y through the waterplane's
centre (0, 0, 0), positive when the up-wave edge (x < 0) rises (a right-handed rotation about
y moves a point (x, 0, z) by θ (z, 0, −x)). Dimensionless forms (ρ water density, g gravity):
added mass A₁₁, A₃₃ / (ρD³), A₁₅ / (ρD⁴), A₅₅ / (ρD⁵); damping B / (ρωD^n) alike; excitation
F₁, F₃ / (ρ g a D²), F₅ / (ρ g a D³); RAOs ξ₁/a, ξ₃/a, ξ₅/(k a); drift F_d / (ρ g a² D).

The free disk's RAOs and drift are those of a uniform disk whose thickness is its draft over
``--density-ratio`` (ρ_ice/ρ_w; the lab's 636/1000 by default): the thickness enters only its
pitch inertia and centre of gravity, which move a thin disk's pitch little (the table records by
how much, against a second density ratio). floewarp recomputes the RAOs of each case from the
coefficients and the case's own mass, thickness and mooring.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr
from disk_bodies import DIAMETER, DOFS, GRAVITY, MESH, REFINED_MESH, THETA, WATER_DENSITY, disk_body, maruo_surge_drift

#: Table axes of the shipped file: kD log-spaced 0.04-12.8 (λ/D from 157 down to 0.49), kh from
#: shallow (λ/h = 21) to deep (kh beyond the last node is deep water), d/D from plates to pancakes.
KD_NODES = np.geomspace(0.04, 12.8, 26)
KH_NODES = np.array([0.3, 0.6, 1.2, 2.4, 4.8])
DRAFT_NODES = np.array([0.01, 0.02, 0.04, 0.08, 0.16])
QUICK_AXES = (np.array([0.5, 1.0, 2.0]), np.array([1.2, 4.8]), np.array([0.02, 0.04]))
#: Bottom clearance the BEM needs: depth h ≥ d + 0.1 D (nodes shallower than this are NaN).
MIN_CLEARANCE = 0.1
def solve_node(body, inertia, stiffness, kd: float, kh: float):
    """One (kD, kh) node: capytaine's dataset for the three DOFs, its RAOs and the mean drift."""
    import capytaine as cpt  # the [hydro] extra: this study only

    wavenumber = kd / DIAMETER
    depth = kh / wavenumber
    omega = float(np.sqrt(GRAVITY * wavenumber * np.tanh(kh)))
    test = xr.Dataset(coords={"omega": [omega], "wave_direction": [0.0], "radiating_dof": list(DOFS),
                              "water_depth": [depth], "rho": [WATER_DENSITY], "g": [GRAVITY], "theta": THETA})
    dataset = cpt.BEMSolver().fill_dataset(test, body, progress_bar=False, hydrostatics=False)
    labels = {"influenced_dof": list(DOFS), "radiating_dof": list(DOFS)}
    dataset["inertia_matrix"] = xr.DataArray(inertia, dims=("influenced_dof", "radiating_dof"), coords=labels)
    dataset["hydrostatic_stiffness"] = xr.DataArray(stiffness, dims=("influenced_dof", "radiating_dof"), coords=labels)
    rao = cpt.post_pro.rao(dataset)
    # The far field's finite-depth constants are disk_bodies.maruo_coefficients' (capytaine 3.0.0's
    # own far_field_mean_drift_force is off where the water is not deep for the wave).
    kochin = dataset.kochin_diffraction.isel(omega=0, wave_direction=0, water_depth=0, missing_dims="ignore") + sum(
        rao.isel(omega=0, wave_direction=0, water_depth=0, missing_dims="ignore").sel(radiating_dof=dof)
        * dataset.kochin_radiation.isel(omega=0, water_depth=0, missing_dims="ignore").sel(radiating_dof=dof)
        for dof in DOFS)
    drift = maruo_surge_drift(np.asarray(kochin.transpose(..., "theta").values).ravel(), np.asarray(THETA), omega,
                              wavenumber, depth, WATER_DENSITY)
    squeeze = {"omega": 0, "water_depth": 0, "rho": 0, "g": 0, "wave_direction": 0}

    def pick(array, **where):
        selected = array.sel(**where)
        return complex(selected.isel({k: 0 for k in squeeze if k in selected.dims}).values.ravel()[0])

    added = {(i, j): pick(dataset.added_mass, influenced_dof=i, radiating_dof=j).real for i in DOFS for j in DOFS}
    damping = {(i, j): pick(dataset.radiation_damping, influenced_dof=i, radiating_dof=j).real for i in DOFS for j in DOFS}
    excitation = {i: pick(dataset.excitation_force, influenced_dof=i) for i in DOFS}
    motion = {i: pick(rao, radiating_dof=i) for i in DOFS}
    return omega, added, damping, excitation, motion, drift


def dimensionless(kd, kh, omega, added, damping, excitation, motion, drift):
    """The table's variables at one node (see the module docstring for the forms)."""
    rho, g, D = WATER_DENSITY, GRAVITY, DIAMETER
    k = kd / D
    return {
        "surge_added_mass": added["Surge", "Surge"] / (rho * D**3),
        "heave_added_mass": added["Heave", "Heave"] / (rho * D**3),
        "surge_pitch_added_mass": 0.5 * (added["Surge", "Pitch"] + added["Pitch", "Surge"]) / (rho * D**4),
        "pitch_added_mass": added["Pitch", "Pitch"] / (rho * D**5),
        "surge_damping": damping["Surge", "Surge"] / (rho * omega * D**3),
        "heave_damping": damping["Heave", "Heave"] / (rho * omega * D**3),
        "surge_pitch_damping": 0.5 * (damping["Surge", "Pitch"] + damping["Pitch", "Surge"]) / (rho * omega * D**4),
        "pitch_damping": damping["Pitch", "Pitch"] / (rho * omega * D**5),
        "surge_excitation": excitation["Surge"] / (rho * g * D**2),
        "heave_excitation": excitation["Heave"] / (rho * g * D**2),
        "pitch_excitation": excitation["Pitch"] / (rho * g * D**3),
        "surge_rao": motion["Surge"],
        "heave_rao": motion["Heave"],
        "pitch_rao": motion["Pitch"] / k,
        "drift_force": drift / (rho * g * D),
    }


UNITS = {
    "surge_added_mass": ("A11 / (rho D^3)", "surge added mass"),
    "heave_added_mass": ("A33 / (rho D^3)", "heave added mass"),
    "surge_pitch_added_mass": ("A15 / (rho D^4)", "surge-pitch coupled added mass (symmetrised)"),
    "pitch_added_mass": ("A55 / (rho D^5)", "pitch added moment of inertia about the waterplane centre"),
    "surge_damping": ("B11 / (rho omega D^3)", "surge radiation damping"),
    "heave_damping": ("B33 / (rho omega D^3)", "heave radiation damping"),
    "surge_pitch_damping": ("B15 / (rho omega D^4)", "surge-pitch coupled radiation damping (symmetrised)"),
    "pitch_damping": ("B55 / (rho omega D^5)", "pitch radiation damping"),
    "surge_excitation": ("F1 / (rho g a D^2)", "surge excitation force, Froude-Krylov plus diffraction"),
    "heave_excitation": ("F3 / (rho g a D^2)", "heave excitation force"),
    "pitch_excitation": ("F5 / (rho g a D^3)", "pitch excitation moment"),
    "surge_rao": ("xi1 / a", "free disk's surge response (complex amplitude per unit wave amplitude)"),
    "heave_rao": ("xi3 / a", "free disk's heave response"),
    "pitch_rao": ("xi5 / (k a)", "free disk's pitch response per unit wave slope"),
    "drift_force": ("F_drift / (rho g a^2 D)", "mean (second-order) drift force along the wave, far-field formula"),
}


def solve_grid(kd_nodes, kh_nodes, draft_nodes, mesh, density_ratio, label=""):
    """Every node of the grid: a dict of arrays shaped (kD, kh, d/D), NaN where the depth is too
    shallow for the draft; and the panel counts per draft."""
    shape = (len(kd_nodes), len(kh_nodes), len(draft_nodes))
    values = {name: np.full(shape, np.nan + 0j) for name in UNITS}
    panels = []
    total = int(np.prod(shape))
    done, started = 0, time.perf_counter()
    for c, draft in enumerate(draft_nodes):
        body, inertia, stiffness, hull_faces, lid_faces = disk_body(draft, mesh, density_ratio)
        panels.append((hull_faces, lid_faces))
        for b, kh in enumerate(kh_nodes):
            for a, kd in enumerate(kd_nodes):
                done += 1
                if kh / kd < draft + MIN_CLEARANCE:
                    continue
                node = dimensionless(kd, kh, *solve_node(body, inertia, stiffness, kd, kh))
                for name, value in node.items():
                    values[name][a, b, c] = value
            elapsed = time.perf_counter() - started
            print(f"{label}d/D {draft:.3f} kh {kh:.2f}: {done}/{total} nodes, {elapsed:.0f} s "
                  f"(about {elapsed / done * (total - done):.0f} s left)", flush=True)
    return values, panels


def to_dataset(values, kd_nodes, kh_nodes, draft_nodes) -> xr.Dataset:
    """The table as CF-style NetCDF variables: complex coefficients as _real/_imag pairs."""
    coords = {
        "kD": ("kD", kd_nodes, {"long_name": "wavenumber times disk diameter", "units": "1"}),
        "kh": ("kh", kh_nodes, {"long_name": "wavenumber times water depth (beyond the last node: deep water)",
                                "units": "1"}),
        "draft_over_diameter": ("draft_over_diameter", draft_nodes,
                                {"long_name": "disk draft over diameter, d/D = (T/D) rho_ice/rho_w", "units": "1"}),
    }
    dims = ("kD", "kh", "draft_over_diameter")
    variables = {}
    for name, (form, long_name) in UNITS.items():
        value = values[name]
        if np.all(np.nan_to_num(value.imag) == 0.0):
            variables[name] = (dims, value.real, {"long_name": long_name, "units": "1", "definition": form})
        else:
            for part, data in (("real", value.real), ("imag", value.imag)):
                variables[f"{name}_{part}"] = (dims, data, {"long_name": f"{long_name}, {part} part", "units": "1",
                                                            "definition": form})
    return xr.Dataset(variables, coords=coords)


def relative_change(coarse: dict, fine: dict) -> dict:
    """max |fine − coarse| / max |fine| of each variable over the refinement line."""
    return {name: float(np.nanmax(np.abs(fine[name] - coarse[name])) / np.nanmax(np.abs(fine[name])))
            for name in UNITS}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="a 3 x 2 x 2 grid, written to floewarp-output/")
    parser.add_argument("--out", default=None, help="NetCDF path (default: floewarp/data/hydrodynamic_table.nc, "
                                                    "or floewarp-output/hydrodynamic_table_quick.nc with --quick)")
    parser.add_argument("--density-ratio", type=float, default=0.636,
                        help="rho_ice / rho_w of the free disk whose RAOs and drift are stored (the lab's 636/1000)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/hydrodynamic_table.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    import capytaine as cpt  # the [hydro] extra: this study only

    cpt.set_logging("ERROR")
    root = Path(__file__).resolve().parents[1]
    if args.quick:
        kd_nodes, kh_nodes, draft_nodes = QUICK_AXES
        out = Path(args.out or root / "floewarp-output" / "hydrodynamic_table_quick.nc")
    else:
        kd_nodes, kh_nodes, draft_nodes = KD_NODES, KH_NODES, DRAFT_NODES
        out = Path(args.out or root / "floewarp" / "data" / "hydrodynamic_table.nc")
    started = time.perf_counter()
    values, panels = solve_grid(kd_nodes, kh_nodes, draft_nodes, MESH, args.density_ratio)

    # Mesh convergence: the kD lines of the thinnest and the thickest draft at an intermediate depth,
    # on a finer mesh.
    line_kh = kh_nodes[-2:-1]
    line_drafts = np.array([draft_nodes[0], draft_nodes[-1]])
    line = {name: values[name][:, -2:-1, [0, -1]] for name in UNITS}
    refined, refined_panels = solve_grid(kd_nodes, line_kh, line_drafts, REFINED_MESH, args.density_ratio, "refined: ")
    change = relative_change(line, refined)
    line_draft = draft_nodes[:1]
    line = {name: values[name][:, -2:-1, :1] for name in UNITS}
    # The density ratio of the stored RAOs and drift: the same line for sea ice (917/1025).
    other_ratio = 0.895
    density_line, _ = solve_grid(kd_nodes, line_kh, line_draft, MESH, other_ratio, f"density {other_ratio}: ")
    density_change = {name: float(np.nanmax(np.abs(density_line[name] - line[name])) / np.nanmax(np.abs(line[name])))
                      for name in ("surge_rao", "heave_rao", "pitch_rao", "drift_force")}

    table = to_dataset(values, kd_nodes, kh_nodes, draft_nodes)
    table["mesh_refinement_change"] = (("variable",), [change[name] for name in UNITS], {
        "long_name": "max |refined - table| / max |refined| along kD, at the first and last d/D nodes and kh node "
                     f"{float(line_kh[0])}", "units": "1"})
    table = table.assign_coords(variable=("variable", list(UNITS)))
    table.attrs.update({
        "title": "Linear potential-flow coefficients of a floating disk (surge, heave, pitch), dimensionless",
        "Conventions": "CF-1.10",
        "institution": "floewarp",
        "source": f"capytaine {cpt.__version__} BEM (Delhommeau Green function, lid for irregular frequencies)",
        "history": f"{datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}: "
                   f"python studies/hydrodynamic_table.py {' '.join(sys.argv[1:] if argv is None else argv)}",
        "references": "Yiew et al. (2016, 2017); Babarit & Delhommeau (2015), capytaine; Maruo (1960) drift",
        "comment": "Complex amplitudes q(t) = Re[q e^{-i omega t}] per incident elevation Re[a e^{i(kx - omega t)}] "
                   "at the disk centre; pitch about +y through the waterplane centre. RAOs and drift are those of "
                   "a free uniform disk with thickness = draft / density_ratio; NaN: depth below draft + 0.1 D.",
        "capytaine_version": cpt.__version__,
        "density_ratio": args.density_ratio,
        "density_ratio_change": (f"max relative change of the RAOs and drift along the refinement line at density "
                                 f"ratio {other_ratio}: " + ", ".join(f"{k} {v:.3g}" for k, v in density_change.items())),
        "mesh": (f"surface of revolution, {MESH['radial']} radial panels clustered at the rim (r = R sin(pi s/2)), "
                 f"{MESH['around']} around, side wall max({MESH['wall_min']}, ceil({MESH['wall_per_D']} d / D)) panels clustered at the bottom corner "
                 "(z = -d cos(pi s/2)); "
                 "lid at z = -0.001 d; panels (hull, lid) per d/D node: "
                 + ", ".join(f"{d:g}: {h}+{lid}" for d, (h, lid) in zip(draft_nodes, panels))),
        "refined_mesh": (f"{REFINED_MESH['radial']} radial, {REFINED_MESH['around']} around, wall "
                         f"max({REFINED_MESH['wall_min']}, ceil({REFINED_MESH['wall_per_D']} d / D)); panels "
                         + ", ".join(f"{h}+{lid}" for h, lid in refined_panels)),
        "mesh_refinement_max_change": float(max(change.values())),
        "elapsed_s": round(time.perf_counter() - started, 1),
    })
    out.parent.mkdir(parents=True, exist_ok=True)
    encoding = {name: {"dtype": "float32"} for name in table.data_vars if name != "mesh_refinement_change"}
    table.to_netcdf(out, engine="h5netcdf", encoding=encoding)
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} kB) in {time.perf_counter() - started:.0f} s")
    print("mesh refinement, max relative change along kD:")
    for name, value in change.items():
        print(f"  {name:24s} {value:.4f}")
    print("density ratio", other_ratio, "against", args.density_ratio, ":", table.attrs["density_ratio_change"])


if __name__ == "__main__":
    main()
