"""Diedrichsen 2007 (Current Biology, Suppl.): Figs S1 and S3, the control gains and the
stiffness fit, on the Euclidean model and on the MuJoCo pair.

Model (Suppl. eqs S1–S10; :mod:`mjofc.models.diedrichsen` and
:mod:`mjofc.tasks.experiments.diedrichsen`, whose docstrings give the state layout and every
reading): per hand and axis, position, velocity, force (inertia 0.5 kg), two 40-ms muscle
filters, a target state and four 15-ms sensory filter stages (the fourth sensed); exponentially
rising position/velocity costs up to MT = 900 ms (τcost = 51 ms, c_p = 40 m⁻², c_v = 5 s²/m²,
w_u = 5·10⁻⁵); Riccati (S10) + Kalman gains with sensory noise 0.02 m, 0.2 m/s, 1 N relative to
state noise 1. Chosen here: Δt = 10 ms, the hands 20 cm apart reaching 10 cm forward, a lateral
field F_x = ±b v_y with b = 5 N·s/m on the left hand, and the perturbed arm's stiffness (fitted
in the paper: 129.9 N/m) as a lateral spring. The controller's internal model has neither field
nor stiffness (step 5 of the supplement's simulation loop). Mean traces are noise-free runs of
that loop; the trial figures add ±1 s.d. of ``ctx.trials`` trials with the paper's sensory
noise (no motor noise).

Claims (:mod:`.metrics`). Paper claims, each quoting the supplement: dependent control with one
cursor (gains coupled); the unperturbed hand shares the correction with one cursor and the
perturbed hand corrects in every condition (over the noisy trials, by more than 3 standard
errors); Fig. S3's trends (every step of the stiffness sweep, Spearman p < 0.01) and the sharing
at every stiffness; on the pair, the Euclidean model's sign and order of magnitude. Checks (what
the structure forces): with two cursors the gains are block-diagonal and the unperturbed hand
does not respond, at every stiffness; the stiffness fit recovers the stiffness of data simulated
by the same model (the paper's fit to its measured data cannot be repeated without the data).
Departure: "for the one-cursor task, all L_t have nonzero off-diagonal entries" — the last 3 L_t
(2 on the pair) have none, as the supplement's own equations imply (:func:`.metrics.gains_claims`).

Sizes of the one-cursor between-hand response: the between-hand correction (0.040) is a
displacement share — the unperturbed hand's displacement against the field as a fraction of
the uncorrected perturbation, against 0.91 for the perturbed hand, so about 4 % of the
within-hand share — while its peak displacement and peak lateral-velocity change are about half
of the perturbed hand's (0.53, 0.50: a velocity response, measured against the perturbed hand's
remaining displacement). The supplement gives no formula for its "correction rate"; its text
("more of the correction is performed by the mechanical resistance of the arm", "the exact
sharing of correction between the arms") describes a share, and the shares are what Fig. S3's
claims test (details in :mod:`.metrics`).

Plants. ``diedrichsen2007-gains``, ``-figS1``, ``-figS3`` and ``-fit`` run on ``--plant linear``
(the Euclidean model) and ``--plant mujoco`` (the same experiment on the MJCF pair of two
two-link arms, :mod:`mjofc.tasks.experiments.bimanual`); ``diedrichsen2007-mujoco`` runs the
gains and Fig. S1 on the pair together and compares them with the Euclidean model. Both plants
produce the same metric names, and each claim is written once, as a function of those metrics
(:mod:`.metrics`).

Modules, lower first (each imports only those before it):

    metrics    parameters, the shared metrics and claims of both plants
    euclidean  the Euclidean model built and solved per cursor, its field responses, corrections
    pair       the MuJoCo pair's runs (experiment, corrections, Fig. S1 trials)
    figures    every figure
    gains, fig_s1, fig_s3, fit   the reproductions (``diedrichsen2007-gains``, ``-figS1``, ...)
    mujoco     ``diedrichsen2007-mujoco``

Importing this package imports the reproduction modules, which registers them.
"""

from . import fig_s1, fig_s3, fit, gains, mujoco  # noqa: F401  (registers the reproductions)
