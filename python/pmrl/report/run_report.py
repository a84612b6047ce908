"""Every figure of one run (``pmrl report RUN``), each a PNG with the CSV of its numbers.

In order, for a ``sim`` run (a ``robot`` run, §IV, uses the paper's numbers of its experiment):

1. the final greedy walk (the run's final evaluation, with its trace) and the u ≡ 0 walk from
   the same start;
2. Fig. 3 (``fig3_pattern``; for a robot run Fig. 8, ``fig8_state_machine_pattern``): the
   nominal pattern over one cycle, its via-points, the modulated ones, and the swing leg's
   pattern as the learned action at the start state shifts it;
3. Fig. 4 (``fig4_stick_figures``): u ≡ 0 and the final walk as stick figures along the ground;
4. Fig. 5 / 11 (``fig5_learning_curve`` / ``fig11_learning_curve``): the learning curve;
5. Fig. 6 / 12 (``fig6_value_function`` / ``fig12_value_function``): V(d, ḋ) with the final
   walk's section states;
6. Fig. 7 (``fig7_phase_portrait``): the final walk's phase portrait, section loci and speed;
7. ``receptive_fields``: the Poincaré maps' fields coloured by u.
"""

from __future__ import annotations

import os
from pathlib import Path

from pmrl.figures.curves import ReportFiles, learning_curve
from pmrl.figures.fields_figure import receptive_fields
from pmrl.figures.value_map import value_function
from pmrl.report.pattern_figure import pattern_figure, walker_pattern
from pmrl.report.walk_figures import phase_portrait, stick_figures
from pmrl.run import Run, evaluations_csv, load_run, trials_csv

REPORT_DIR = "report"
"""Default folder of the figures inside the run directory."""


def is_robot_run(run: Run) -> bool:
    """Whether the run follows the paper's robot protocol (§IV: the state machine's pattern)."""
    return run.config.walker.get("pattern") == "state_machine"


def report(
    run: Run | str | os.PathLike[str], out_dir: str | os.PathLike[str] | None = None
) -> dict[str, ReportFiles]:
    """Writes every figure of ``run`` into ``out_dir`` (default ``<run>/report``); returns them
    by name (see the module doc)."""
    run = run if isinstance(run, Run) else load_run(run)
    out = Path(out_dir) if out_dir is not None else run.run_dir / REPORT_DIR
    robot = is_robot_run(run)
    name = run.run_dir.name
    learned = run.walk()
    nominal = run.walk(policy="nominal")
    files: dict[str, ReportFiles] = {}
    pattern_name = "fig8_state_machine_pattern" if robot else "fig3_pattern"
    files[pattern_name] = pattern_figure(
        walker_pattern(run.config.walker),
        out / f"{pattern_name}.png",
        learned=learned,
        title="State machine's recorded pattern" if robot else "Nominal pattern (human gait × 0.7)",
    )
    files["fig4_stick_figures"] = stick_figures(
        nominal,
        learned,
        out / "fig4_stick_figures.png",
        title=f"Before and after learning ({name})",
    )
    curve = "fig11_learning_curve" if robot else "fig5_learning_curve"
    files[curve] = learning_curve(
        trials_csv(run.run_dir), out / f"{curve}.png", title=f"Learning curve ({name})",
        greedy=evaluations_csv(run.run_dir),
    )
    value = "fig12_value_function" if robot else "fig6_value_function"
    files[value] = value_function(
        run.learner,
        out / f"{value}.png",
        title=f"V(d, ḋ) after {run.completed_trials} trials",
        visited=[(s.x[0], s.x[1], s.section) for s in learned.sections if s.section is not None],
    )
    files["fig7_phase_portrait"] = phase_portrait(
        learned, out / "fig7_phase_portrait.png", title=f"Final greedy walk ({name})"
    )
    files["receptive_fields"] = receptive_fields(
        run.learner, out / "receptive_fields.png", title=f"Poincaré maps' receptive fields ({name})"
    )
    return files
