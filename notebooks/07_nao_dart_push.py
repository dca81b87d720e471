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
# # 07 · NAO in DART under a lateral push (Sim. 1, Fig. 3)
#
# The same IS-MPC object that drove the LIP now drives a full-body NAO in DART
# (`ismpc_edu.dart.simulate_dart`): IS-MPC integrates its prediction model (16) with
# $w_m^k$ to make the CoM reference, a kinematic controller tracks it and the footsteps,
# the physics runs, and the ZMP is *measured* from the contact forces. From $t = 2.5$ s a
# constant lateral push acts on the torso; the controller never reads it: the observer
# estimates $\hat w$ from the measured CoM and ZMP, and $w_m^k = \hat w(t_k)$.
#
# Differences from the paper, stated: our NAO model (NAO H25 V4 link masses) weighs
# 5.1954 kg, so the paper's $w = 0.71$ m/s² is a 3.69 N push (the paper's 3.2 N implies
# 4.5 kg, notebook 06); the model cannot reach $\bar z_c = 0.33$ m (0.278 m with straight
# legs), so it walks at 0.26 m ($\eta = 6.14$ 1/s). With the paper's $r = 0.071$ the
# restricted box is empty (notebook 06), so the robust run rides on the declared fallback.

# %%
import os

TEST_MODE = os.environ.get("ISMPC_EDU_TEST") == "1"

# %matplotlib widget

# %%
from ismpc_edu.widgets.dart_dashboard import DartComparison, dart_available

ok, why = dart_available()
print("DART plant available:", ok, "" if ok else why)

# %% [markdown]
# ## Nominal vs robust, side by side
#
# The button runs both controllers (a few seconds each) and then shows a MeshCat
# animation of the two robots side by side (red: nominal, blue: robust; use the
# *Animations* panel to pause or scrub) and the CoM/ZMP on the lateral axis. In CI the
# runs are shortened (`TEST_MODE`).

# %%
push = DartComparison("push", duration=4.0 if TEST_MODE else 10.0)
push.widget

# %%
if ok:
    snap = push.run()
    for kind, s in snap.summaries.items():
        print(f"{kind:8s}: fell {s['fell']} (t = {s['fall_time']}), infeasible QPs "
              f"{s['infeasible_steps']}, steps {s['steps_completed']}, lateral CoM offset "
              f"after the push {s['mean_lateral_com_offset'] * 1e3:+.1f} mm")

# %% [markdown]
# The robust robot leans to the right (against the push, $-w_m/\eta^2 \approx -19$ mm at
# $\eta = 6.14$); the nominal one is pushed out of its feet and falls.
#
# ## A static figure for the slides
#
# `plot_comparison` overlays CoM and ZMP of both runs against time (the paper's Fig. 3,
# bottom).

# %%
if ok:
    from ismpc_edu.viz.plots import plot_comparison

    fig = plot_comparison([snap.results["nominal"], snap.results["robust"]], axis=1)

# %% [markdown]
# ## Exercise 7.1 — the push force
#
# Eq. (9) is per unit mass. Write `push_force(mass, w)`: the force that produces the
# disturbance $w$ on a robot of mass `mass`.

# %%
from ismpc_edu.exercises import check_push_force


def push_force(mass, w):
    # YOUR CODE HERE
    raise NotImplementedError


check_push_force(push_force)

# %% [markdown]
# ## Drive the NAO yourself
#
# ### The sliders drive DART
#
# The dashboard above has the paper's knobs: **Δmax** (the range of the disturbance
# class (11)), **r** (the slope of the restriction (19)), the kind of **R(t)**, and
# **w_m**, the push's acceleration (the mid-range of (9): 0.71 m/s² in Sim. 1). Move one:
# the status of Props. 1-2 beside the sliders changes at once (is $r \ge r_{min}$ of (22)
# and (23)? is $r \le d/(2T_c)$, Eq. (20)? for another R(t): the condition (24)); on
# release DART re-runs — only the robust robot, unless w_m changed — with the progress
# bar moving, and the plots and the 3D robots are replaced together when it ends (about
# 1-2 s for a 10 s run on an idle laptop).
#
# **Try:** lower r below $d/(2T_c) = 0.025$ m/s — the restricted box is no longer empty,
# and the infeasible QPs of the robust run drop from every tick (1000 in 10 s) to about a
# hundred (r = 0.02, measured here); raise w_m until the robust robot falls too (it did at
# 1.5 m/s²); set R(t) to *none* (robust stability constraint only).
#
# The same from code (several values, then one run):

# %%
push.auto.value = False  # change several values, then run once
push.r.value = 0.02
push.delta_max.value = 0.02
push.auto.value = True
if ok:
    snap = push.run()
    for kind, s in snap.summaries.items():
        print(f"{kind:8s}: fell {s['fell']}, infeasible QPs {s['infeasible_steps']} "
              f"({'simulated now' if kind in snap.rerun else 'cached'})")

# %% [markdown]
# ### Push it live
#
# Press **walk**: the NAO walks in DART, live in the 3D view (over the notebook's own
# connection, at real time or slower: the *speed* slider), nominal and robust side by
# side (or one of them). Press **push left / right / forward**: a force of the chosen
# size acts on the CoM for the chosen time. The controller is not told — the observer
# estimates it ($\hat w$, plot (b)) and robust IS-MPC uses that estimate as $w_m$. The
# plots scroll with the walk; a fall is listed as an event and marked on the plots.
#
# **Try:** 8 N for 0.3 s to the left, once each robot has taken a few steps. Then find
# the smallest push that makes the robust robot fall too, and compare it with the
# nominal one's.

# %%
from ismpc_edu.widgets.dart_live import DartLive

live = DartLive("both", duration=12.0)
live.widget

# %%
if TEST_MODE:  # in CI: a short scripted walk with one push (students press the buttons)
    live.walk_for(1.0)
    live.push("left", 8.0, 0.3)
    live.walk_for(0.5)
    print("lateral CoM [m]:", live.lateral_com())
