# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 00 · Start here: robust IS-MPC for humanoid gait, in ten notebooks
#
# This course teaches, computes and shows the method of Smaldone, Scianca, Modugno,
# Lanari and Oriolo, *ZMP Constraint Restriction for Robust Gait Generation in
# Humanoids*: Intrinsically Stable MPC (IS-MPC) made robust to unknown pushes and slopes
# by a **robust stability constraint** (Eq. 15) and a **restricted ZMP constraint**
# (Eqs. 17-19), with the recursive-feasibility bounds of **Propositions 1-2**
# (Eqs. 22-23). You will move from a one-line pendulum model (the LIP) to a full-body NAO
# simulated in DART, which you push yourself.
#
# ## How to run it
#
# | where | how |
# |---|---|
# | your computer (Linux, macOS, WSL) | in the repository: `./dev lab` — installs everything into `.venv` (1-2 min the first time) and opens JupyterLab on `notebooks/` |
# | Binder | the *launch binder* badge of the README (`binder/requirements.txt` pins the tested versions); nothing to install |
# | a JupyterHub | in a terminal of the hub: `python3 -m venv ~/ismpc && ~/ismpc/bin/pip install -e '.[lab,dart,sweep,dashboard]' && ~/ismpc/bin/python -m ipykernel install --user --name ismpc`, then choose the kernel *ismpc* (the student's extras: not `course`, nbgrader's instructor tools) |
# | a lecture (no code) | `.venv/bin/voila notebooks/dashboards/restriction.ipynb` (also `lip`, `nominal`, `disturbance`, `sweep`, `dart_push`, `dart_ramps`, `dart_live`) |
#
# The 3D views are widgets that talk over the notebook's own connection, so they work on
# Binder and JupyterHub too (no port to forward). Run each notebook top to bottom
# (*Run → Run All Cells*); the dashboards answer as you move their sliders.
#
# **Instructors:** the multi-step exercises of notebook 09 are also an nbgrader assignment:
# `./dev course generate` writes the student version, `./dev course grade --student NAME
# --submission FILE.ipynb` grades one (see `course/README.md`).

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %% [markdown]
# ## The symbols, with their units
#
# Every symbol of the notebooks, where the paper defines it, where it lives in the
# package, and its value for the two presets: `paper` (the paper's NAO, $z_c = 0.33$ m)
# and `nao_dart` (our DART NAO model walks at $z_c = 0.26$ m). The values are computed
# from the presets, not typed in. Positions are per axis: $x$ forward, $y$ to the left.

# %%
from ismpc_edu.course.course_map import glossary_widget

glossary_widget()

# %% [markdown]
# Three facts to keep in mind through the course:
#
# * **$w$ is an acceleration** (m/s²): Eq. (9) is written per unit mass, so a push of
#   $F$ newtons on a robot of mass $m$ is $w = F/m$ (the paper's 3.2 N ↔ 0.71 m/s²).
# * **$x_u$ is a position** (m): $\dot x_c/\eta$ has units (m/s)/(1/s) = m.
# * **$R(t)$ is a distance** (m) and $r$ a speed (m/s): the box loses $2R$ in width.
#
# ## Which notebook covers what
#
# The paper's sections and equations, what you will be able to do afterwards, an
# estimated time, and what the notebook's main figure should look like when it works
# (if yours looks different, something is off: compare before moving on).

# %%
from IPython.display import HTML, display

from ismpc_edu.course.course_map import course_map_html

display(HTML(course_map_html()))

# %% [markdown]
# **Suggested paths.** A 90-minute lecture: 01 → 02 (dashboard only) → 04 → 07. A
# self-study week: all notebooks in order, with their exercises, then notebook 09 (the
# graded assignment's exercises). A researcher in a hurry: 04, 05, 06 and the README's
# *What we found against the paper*.
#
# ## How the exercises work
#
# Each notebook ends with exercises: you write a small function in place of
# `raise NotImplementedError`, run the check below it, and get a green or red box that
# says *why* (a sign, a missing factor, the paper's own printed typo). Numbers are
# compared to a stated relative tolerance and in stated units. Notebook **09** has three
# multi-step exercises (the restricted ZMP constraint, r tuned against the adversary, the
# robust stability constraint in the QP), with hints that open on a click, points and a
# scoreboard; they are also the graded nbgrader assignment.
#
# ## Exercise 0.1 — the LIP's natural frequency
#
# Write `eta(com_height, gravity)`: $\eta = \sqrt{g/z_c}$ of Eq. (1), in 1/s
# (`com_height` in m, `gravity` in m/s²).

# %%
from ismpc_edu.course.exercises import check_eta


def eta(com_height, gravity):
    # YOUR CODE HERE
    raise NotImplementedError


check_eta(eta)

# %% [markdown]
# A hint, revealed on a click, as the multi-step exercises have them:

# %%
from ismpc_edu.course.exercises.multistep import hints

hints("restricted_zmp", "restricted_bounds")
