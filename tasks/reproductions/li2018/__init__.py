r"""Li, Mazzoni, Song & Qian 2018: one fixed infinite-horizon policy (K, L) for every condition.

The point of the paper is literal here: :func:`.common.policy` solves eqs 2.10–2.13 once per
plant (cached) and every condition of every reproduction is simulated with that same object
(``run_map`` ships it to worker processes; in-process runs pass the very object, which
:data:`.common.POLICY_LOG` records). Each reproduction reports the policy's fingerprint and a
claim that one (K, L) drove all of its conditions.

One module per figure group, each with its parameters (and their sources) at the top, then
build → solve → simulate → measure → plot; the choices the paper leaves open are stated in
each module's docstring:

    common     shared parameters, the policy, conditions, batched simulation, single-trial measures
    fig1_3     initial vs terminal vision (§2.1, Figs 1–3)
    fig4_5     target jumps farther/nearer at 0.1–0.4 s (§2.2, Figs 4–5)
    fig6       an undetected jump with the hand invisible (§2.2, Fig. 6)
    fig7_9     submovement decomposition (§2.3, Figs 7–9)
    fig10      2-D perpendicular jumps on the point mass (§2.4, Fig. 10)
    figures    the plots
"""

from . import fig1_3, fig4_5, fig6, fig7_9, fig10  # noqa: F401  (each registers its reproduction)
