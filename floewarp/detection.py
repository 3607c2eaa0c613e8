"""How collisions are found in tracked runs: the options of ``floewarp.experiments``' detection.

Kept apart from the toolkit (which needs scipy, pandas and the engine) so that the command line
can declare every option, with its default, without importing any of them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .measures import MERGE_RADIUS
from .options import OptionRange

#: How the gap between the closest edges is formed from a tracker's positions (DetectionOptions.gap_from).
GAP_CONVENTIONS = {
    "centres": "absolute centres: each body's position is its disk's centre, s = |x2 − x1| − D",
    "body_local": "body-local: each body was defined where it rested, s = s0 + d (x2 − x1) in the tracker's frame",
    "first_frame": "from the first frame: s = s0 + d [(x2 − x2(0)) − (x1 − x1(0))]",
}


@dataclass(frozen=True)
class DetectionOptions:
    """The choices by which collisions are found in tracked runs. The defaults are the authors' own
    analysis of their Qualisys exports; Sec. II C as written is ``PAPER_DETECTION``, and each
    alternative is kept so that its effect can be measured.

    gap_from: how the gap s(t) between the closest edges is formed (``GAP_CONVENTIONS``).
    A Qualisys 6D export gives each rigid body's position relative to the origin the body was
    defined with, so the same run can come in two conventions. "centres": the bodies were defined
    at the disks' centres in one frame, s = |x2 − x1| − D (Sec. II C's Eq. 2). "body_local": each
    body was defined where it rested, so at rest both positions are near 0 and s = s0 + d (x2 − x1)
    with the positions as the file gives them (the authors' x1 − (x2 − s0) for d = −1).
    "first_frame": s0 + d [(x2 − x2(0)) − (x1 − x1(0))] in either convention, which assumes the
    disks rest s0 apart at the first frame. "auto" (default) decides per run from the median
    distance |x2 − x1| over the first ``rest_window`` [s]: within ``centres_tolerance`` [m] of D + s0
    is "centres", at most ``local_tolerance`` [m] is "body_local", anything else is refused
    (``GapConventionError``), never analysed.
    lost_frames: frames the tracker lost (NaN in the export). "bridge": each body's lost frames are
    filled by linear interpolation in time between its frames either side (what the tracker's
    gap-fill does before an export), so the record keeps one sample every 1/200 s, the contact
    band can still be reached when the tracker loses a disk at a contact, and the velocity fits
    span the 10 time steps Sec. II C names. "drop": rows where either body is lost are left out
    (a contact inside a burst of lost frames can then be missed, and a fit spans more time).
    Frames lost before a body's first or after its last tracked frame are dropped either way.
    pitched_edges: False (in-plane edges, X ± D/2); True adds the edges' pitch from the tracker's
    pitch, (D/2)(1 − cos θ) per disk (Eq. 9), relative to the first frame.

    method: "authors" (default), "paper" or "apex".
    "authors", the authors' detection as their analysis code does it: a contact sample has a gap
    ≤ ``contact_gap`` [m] (1 mm), or a gap ≤ ``near_gap`` [m] (5 mm) where both disks' positions,
    high-passed, are at least ``jolt`` [m] (0.5 mm) in magnitude: a jolt in both tracks confirms a
    near contact. The high-pass is a causal Butterworth of order ``highpass_order`` (3) with its
    cutoff at ``highpass_cutoff`` (4) times the wave frequency. Contact samples more than
    ``merge_radius`` [s] (2 s) apart start a new group; each group is one collision, at its
    sample of smallest gap. Each disk's velocity is the slope of a linear fit over the
    ``fit_samples`` (10) samples ending at that sample, and over those starting there after it.
    "paper", Sec. II C as written: a contact is a run of samples with s(t) ≤ ``eps`` [m] (3 mm),
    at its sample of smallest gap; contacts within ``merge_radius`` of the first of a group are
    one collision, the closest; velocities from the ``fit_samples`` samples before the contact.
    (The paper then confirmed its events on video, which is not done here.) "apex": the same
    band, keeping a contact only where lines fitted before and after the closest sample close and
    open and meet at a gap ≤ ``apex_tolerance`` [m] (an automatic stand-in for the video check).
    In every method V_col = ½|V1 − V2| (Eq. 3), and the ratio of that speed after the contact to
    that before is the collision's restitution.
    """

    gap_from: str = "auto"
    lost_frames: str = "bridge"
    pitched_edges: bool = False
    method: str = "authors"
    eps: float = 0.003
    merge_radius: float = MERGE_RADIUS
    fit_samples: int = 10
    apex_tolerance: float = 0.001
    contact_gap: float = 0.001
    near_gap: float = 0.005
    jolt: float = 0.0005
    highpass_order: int = 3
    highpass_cutoff: float = 4.0
    rest_window: float = 1.0
    centres_tolerance: float = 0.005
    local_tolerance: float = 0.010

    CHOICES = {"gap_from": ("auto",) + tuple(GAP_CONVENTIONS), "lost_frames": ("bridge", "drop"),
               "method": ("authors", "paper", "apex")}
    RANGES = {"eps": OptionRange(0.0, 0.1, "m", low_open=False), "merge_radius": OptionRange(0.0, 60.0, "s", low_open=False),
              "apex_tolerance": OptionRange(0.0, 0.1, "m", low_open=False),
              "fit_samples": OptionRange(2, 1000, "samples", integer=True),
              "contact_gap": OptionRange(-0.1, 0.1, "m", low_open=False), "near_gap": OptionRange(-0.1, 0.1, "m", low_open=False),
              "jolt": OptionRange(0.0, 0.1, "m", low_open=False),
              "highpass_order": OptionRange(1, 8, "", integer=True),
              "highpass_cutoff": OptionRange(0.0, 100.0, "× the wave frequency"),
              "rest_window": OptionRange(0.0, 600.0, "s"),
              "centres_tolerance": OptionRange(0.0, 1.0, "m"), "local_tolerance": OptionRange(0.0, 1.0, "m")}
    #: Each option's meaning and unit, for ``floewarp analyze --help``.
    HELP = {
        "gap_from": "how the gap is formed: auto (decided per run from the rest distance), centres, body_local or first_frame",
        "lost_frames": "lost frames bridged by linear interpolation in time, or their rows dropped",
        "pitched_edges": "edges pitched by the tracker's pitch (Eq. 9) instead of in-plane edges",
        "method": "detection: authors (their analysis code), paper (Sec. II C as written) or apex",
        "eps": "paper/apex: the contact band on the gap, Sec. II C [m]",
        "merge_radius": "paper/apex: contacts within this of a group's first are one collision; authors: contact "
                        "samples further apart than this start a new collision [s]",
        "fit_samples": "samples of each velocity fit (before and after a contact)",
        "apex_tolerance": "apex: largest gap at which the fitted lines may meet [m]",
        "contact_gap": "authors: a sample with a gap at most this is a contact [m]",
        "near_gap": "authors: a sample with a gap at most this is a contact if both tracks jolt [m]",
        "jolt": "authors: high-passed position both disks must reach at a near contact [m]",
        "highpass_order": "authors: order of the causal Butterworth high-pass",
        "highpass_cutoff": "authors: the high-pass cutoff in multiples of the wave frequency [-]",
        "rest_window": "gap_from auto: the first seconds of the record over which the rest distance is taken [s]",
        "centres_tolerance": "gap_from auto: a rest distance within this of D + s0 is absolute centres [m]",
        "local_tolerance": "gap_from auto: a rest distance at most this is body-local [m]",
    }

    def __post_init__(self):
        if self.gap_from == "tracker":
            raise ValueError("option 'gap_from' = 'tracker' is now 'centres' (the tracker's positions as the disks' "
                             f"centres); use one of {list(self.CHOICES['gap_from'])}")
        for name, allowed in self.CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"option '{name}' = {getattr(self, name)!r}: use one of {list(allowed)}")
        for name, allowed in self.RANGES.items():
            allowed.check(name, getattr(self, name))
        if not isinstance(self.pitched_edges, (bool, np.bool_)):
            raise ValueError(f"option 'pitched_edges' = {self.pitched_edges!r} must be True or False")
        if self.near_gap < self.contact_gap:
            raise ValueError(f"option 'near_gap' = {self.near_gap!r} is below 'contact_gap' = {self.contact_gap!r}; "
                             "a near contact lies between the two [m]")

    def replace(self, **changes) -> DetectionOptions:
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            raise ValueError(f"unknown detection option(s) {unknown}; allowed: {[f.name for f in dataclasses.fields(self)]}")
        return dataclasses.replace(self, **changes)


#: The default detection: the convention decided per run, the authors' method.
DEFAULT_DETECTION = DetectionOptions()
#: Sec. II C as the paper writes it (its 3 mm band, 2 s merge radius, fits before the contact).
PAPER_DETECTION = DetectionOptions(method="paper")
