"""The parameters of one ``exeplan reproduce`` run, and the planning methods it compares."""

from __future__ import annotations

from dataclasses import dataclass

#: The planning methods of the paper's Tables 4 and 5, as ``tables.json`` names them (validated in MuJoCo).
METHODS: tuple[str, ...] = ("literal", "exeplan")
#: The practitioner's baseline (:mod:`exeplan.annotation.tfidf_baseline`): its clauses' sub-goals in mention
#: order through exePlan's interpretation and MLN; a Table 3 column and a method of Tables 4 and 5.
BASELINE: str = "tfidf-svm"
#: Every method ``reproduce`` plans the lab sets with.
PLANNED: tuple[str, ...] = (*METHODS, BASELINE)


@dataclass(frozen=True, slots=True)
class ReproduceConfig:
    """Everything a reproduce run depends on besides the code.

    Parameters
    ----------
    seed : int
        The one seed of the run (the crowd, the seed units, the bootstrap).
    workers, instructions, volunteers : int
        Sizes of the simulated crowd (``instructions`` default: 3 per worker) and of the lab set.
    styles : float
        Share of the crowd's honest workers with a writing style (fragments, speech, non-native, goal
        statements; :mod:`exeplan.collection.crowd.styles`); 0 (default): the crowd writes only as AMT
        workers did (0.25 cost the volunteers' lab set an instruction at seed 7).
    n_seed, n_unlabelled, n_test : int
        Algorithm 1's sizes (the paper's 50 / 4000 / 50).
    selftrain_mode : str
        ``fast`` (same labels as the faithful mode without the useless refits) or ``faithful``.
    detector_C, C, tol, max_iter : float, float, float, int
        The detector SVM's C; the structural SVM's C, tolerance and iteration cap.
    bootstrap : int
        Bootstrap resamples for the confidence intervals.
    simulate : bool
        Validate the plans in the MuJoCo workcell.
    huric : str or None
        HuRIC's folder for the false detections on real robot commands (evaluation only); None: the one
        ``$EXEPLAN_HURIC`` names, else they are skipped. HuRIC is not shipped with exeplan.
    """

    seed: int = 7
    workers: int = 800
    instructions: int | None = None
    volunteers: int = 20
    styles: float = 0.0
    n_seed: int = 50
    n_unlabelled: int = 4000
    n_test: int = 50
    selftrain_mode: str = "fast"
    detector_C: float = 1.0
    C: float = 1.0
    tol: float = 1e-4
    max_iter: int = 200
    bootstrap: int = 1000
    simulate: bool = True
    huric: str | None = None
