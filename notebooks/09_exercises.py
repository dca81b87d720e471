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
# # 09 · Build it yourself: three multi-step exercises
#
# *Robust IS-MPC course — Smaldone, Scianca, Modugno, Lanari, Oriolo, "ZMP Constraint
# Restriction for Robust Gait Generation in Humanoids".*
#
# Three exercises build pieces of the method in steps, each step checked against the
# package: the restricted ZMP constraint, a slope r chosen for a disturbance and verified
# in closed loop against the adversary, and the robust stability constraint inside the
# package's QP. Write each function in place of `raise NotImplementedError` and run the
# cell below it: the check says right or wrong and *why*, with the points. Hints open on a
# click, one at a time. Total: **19 points**. Units: positions in m, times in s,
# velocities in m/s, accelerations (w, Δmax) in m/s². Numbers are compared with the
# package to the relative tolerance each check states.
#
# The scoreboard keeps your points as you go. Later steps may call your earlier functions.
# Instructors: the same exercises, checks and points are the nbgrader assignment
# `robust_ismpc` (`./dev course generate`, `course/README.md`).

# %%
import math
import os

import numpy as np

from ismpc_edu.course.exercises import Scoreboard

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"  # the checks are short: CI runs them all

board = Scoreboard()  # your points, updated by every check below
board


# %% [markdown]
# ## Build the restricted ZMP constraint (Eqs. (17)-(20)) — 5 points
#
# The robust controller keeps the ZMP away from the edges of its box by a margin R(t) that
# grows along the horizon, so that a disturbance the controller did not foresee still
# finds room. You build R(t), the restricted bounds, and find when the box disappears.

# %% [markdown]
# ### Step 1: the linear restriction (19) (1 point)
#
# Write `linear_restriction(r, t)`: $R(t) = r\,t$ for $t \ge 0$ (`t` in s, may be a numpy
# array; `r` in m/s; result in m).
#
# <details><summary><b>Hint 1</b></summary>Eq. (19): R grows linearly with the time into the horizon.</details><details><summary><b>Hint 2</b></summary>Use numpy so that an array <code>t</code> gives an array (<code>np.asarray</code>); (19) is for t &gt;= 0.</details>

# %%
def linear_restriction(r, t):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("restricted_zmp", "linear_restriction", linear_restriction)


# %% [markdown]
# ### Step 2: the restricted bounds (18) (2 points)
#
# Write `restricted_bounds(lower, upper, R)`: the bounds of (18) from the nominal ones of
# (5) and R at the same prediction samples (arrays in m). Return `(new_lower, new_upper)`.
#
# <details><summary><b>Hint 1</b></summary>Eq. (18) moves *both* bounds towards the middle of the box.</details><details><summary><b>Hint 2</b></summary>The lower bound goes up by R, the upper one comes down by R.</details><details><summary><b>Hint 3</b></summary>They are numpy arrays: the arithmetic works element by element; return the pair (lower, upper).</details>

# %%
def restricted_bounds(lower, upper, R):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("restricted_zmp", "restricted_bounds", restricted_bounds)


# %% [markdown]
# ### Step 3: when the box empties (17) (2 points)
#
# Write `empty_time(r, d)`: the time (s) after which the restricted box of width `d` (m)
# is empty under $R = r t$ (`r` in m/s).
#
# <details><summary><b>Hint 1</b></summary>The restricted width is d - 2 R(t).</details><details><summary><b>Hint 2</b></summary>Solve r t = d / 2 for t.</details>

# %%
def empty_time(r, d):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("restricted_zmp", "empty_time", empty_time)


# %% [markdown]
# ## Tune r for a disturbance, and verify it against the adversary (Props. 1-2, Eqs. (20), (22)) — 7 points
#
# Proposition 1 says: if r lies between a lower bound that grows with the disturbance
# range Delta^max and the upper bound (20), the QP stays feasible for every member of the
# class (11)-(12). You compute the bounds, choose r, and the check runs the closed loop
# against worst-case and random class members.

# %% [markdown]
# ### Step 1: gamma^max of Prop. 1 (2 points)
#
# Write `gamma_max(delta_max, eta, delta)`: the bound on gamma in the proof of Prop. 1
# (m), with `delta_max` in m/s², `eta` in 1/s, `delta` in s.
#
# <details><summary><b>Hint 1</b></summary>It is the numerator term of (22) that carries Delta^max.</details><details><summary><b>Hint 2</b></summary>w changes by at most Delta^max per sample; over one sampling interval the unstable mode amplifies that by e^{eta delta}, and w is an acceleration: two factors 1/eta turn it into metres.</details>

# %%
def gamma_max(delta_max, eta, delta):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("tune_r", "gamma_max", gamma_max)


# %% [markdown]
# ### Step 2: the interval of r: (22) and (20) (2 points)
#
# Write `r_interval(gait, delta_max, v_max)` returning `(r_min, r_max)` in m/s: r_min from
# Eq. (22) as printed, with $\mu^{max} = e^{-\eta T_p}(1 - e^{-\eta\delta}) v_{max}/\eta$,
# and r_max from (20). Use `gait.eta`, `gait.delta`, `gait.control_horizon`,
# `gait.preview_horizon`, `gait.zmp_box`.
#
# <details><summary><b>Hint 1</b></summary>(22): r_min = (gamma^max + mu^max) / (delta (1 - e^{-eta T_c})).</details><details><summary><b>Hint 2</b></summary>(20): r T_c &lt;= d / 2.</details><details><summary><b>Hint 3</b></summary>You may call your <code>gamma_max</code> from step 1.</details>

# %%
def r_interval(gait, delta_max, v_max):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("tune_r", "r_interval", r_interval)


# %% [markdown]
# ### Step 3: choose r and verify it in closed loop (3 points)
#
# Write `choose_r(gait, delta_max)` returning the slope r (m/s) you would use. The check
# calls it with the paper's gait, $T_c = 0.2$ s, the MPC re-solved every $\delta$, and
# $\Delta^{max} = 0.05$ m/s², then runs worst-case and random class members in closed
# loop: no QP may lose feasibility once it was feasible. (Notebook 05 shows why the
# printed bound may not be enough.)
#
# <details><summary><b>Hint 1</b></summary>Start from your r_interval: a slope inside it satisfies (22) and (20).</details><details><summary><b>Hint 2</b></summary>The printed (22) treats the current ZMP as free; in this QP it is a state, and the bound for the QP as posed is larger. Notebook 05 computes both forms; <code>help(ismpc_edu.core.feasibility.restriction_slope_bounds)</code> says how.</details><details><summary><b>Hint 3</b></summary>A larger r shrinks the region (21): the first QP may then be infeasible for the initial state, which Prop. 1 excludes by assumption.</details>

# %%
def choose_r(gait, delta_max):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("tune_r", "choose_r", choose_r)


# %% [markdown]
# ## Build the robust stability constraint and solve the QP (Eqs. (7), (15)) — 7 points
#
# The stability constraint is one linear equality on the C ZMP velocities of the control
# horizon. You build its left side and right side, hand them to the package's QP solver
# and compare with the controller's own QP.

# %% [markdown]
# ### Step 1: the left side of (15) (1 point)
#
# Write `stability_weights(eta, delta, C)`: the C weights of the ZMP velocities in (15) (a
# numpy array, dimensionless).
#
# <details><summary><b>Hint 1</b></summary>(15): sum_{i=0}^{C-1} e^{-i eta delta} xdot_z^{k+i} = ...</details><details><summary><b>Hint 2</b></summary><code>np.arange(C)</code> gives i = 0..C-1, and numpy&#x27;s <code>exp</code> works on the whole array.</details>

# %%
def stability_weights(eta, delta, C):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("stability_constraint", "stability_weights", stability_weights)


# %% [markdown]
# ### Step 2: the right side of (15) (2 points)
#
# Write `robust_rhs(x_u, x_z, w_m, tail, eta, delta)` (m/s): positions in m, `w_m` in
# m/s², `tail` in m/s.
#
# <details><summary><b>Hint 1</b></summary>(15) is (7) with x_u replaced by x_u + w_m / eta^2.</details><details><summary><b>Hint 2</b></summary>Start from the right side of (7) (exercise 2.1 of notebook 02) and make that one replacement inside its parenthesis.</details>

# %%
def robust_rhs(x_u, x_z, w_m, tail, eta, delta):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("stability_constraint", "robust_rhs", robust_rhs)


# %% [markdown]
# ### Step 3: your (15) in the package's QP (2 points)
#
# Write `stability_constraint(x_u, x_z, w_m, tail, gait)` returning `(a, b)` from your two
# functions (use `gait.eta`, `gait.delta`, `gait.C`). The check solves the QP with the
# package's DAQP backend with your constraint and the ZMP box, and compares with the
# package.
#
# <details><summary><b>Hint 1</b></summary>Call <code>stability_weights(gait.eta, gait.delta, gait.C)</code> and <code>robust_rhs(...)</code>.</details>

# %%
def stability_constraint(x_u, x_z, w_m, tail, gait):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("stability_constraint", "stability_constraint", stability_constraint)


# %% [markdown]
# ### Step 4: the QP without the box (2 points)
#
# Write `min_norm(a, b)`: the minimiser of $\|u\|^2$ subject to $a^T u = b$ only (m/s).
#
# <details><summary><b>Hint 1</b></summary>Lagrange: 2 u = lambda a, so u is parallel to a.</details><details><summary><b>Hint 2</b></summary>Put u = c a into a^T u = b and solve for c.</details>

# %%
def min_norm(a, b):
    # YOUR CODE HERE
    raise NotImplementedError


# %%
board.check_step("stability_constraint", "min_norm", min_norm)

# %% [markdown]
# ## Your score
#
# The same table as at the top. **Take-away.** Exercise 1 shows why the paper's r = 0.071
# m/s empties the box within T_c = 1 s; exercise 2 that the printed bound (22) can be too
# small for the QP as posed (notebook 05); exercise 3 that the robust controller is the
# nominal QP with x_u moved by w_m/η².

# %%
print(board.summary())
board
