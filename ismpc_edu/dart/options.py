"""Options of the DART closed loop (:class:`DartOptions`) and the gait check every DART run
makes; the loop (:mod:`ismpc_edu.dart.closed_loop`) and its driver
(:mod:`ismpc_edu.dart.simulate_dart`) both read them."""

from __future__ import annotations

from dataclasses import dataclass

from ismpc_edu.core.exceptions import ParameterError, check_range
from ismpc_edu.core.params import GaitParams
from ismpc_edu.dart.blind_walker import BlindOptions
from ismpc_edu.dart.sensing import SensorNoise
from ismpc_edu.dart.stabilizer import StabilizerGains
from ismpc_edu.dart.walker import DEFAULT_WALKING_HEIGHT
from ismpc_edu.dart.world import PhysicsOptions
from ismpc_edu.sim.scenarios import MIDRANGE_SOURCES
from ismpc_edu.sim.state_observer import StateObserverParams

FEEDBACKS = ("estimate", "blend", "observer", "measured", "model")
WHOLEBODY = ("admittance", "stiff")
OBSERVER_MODELS = ("lip", "whole_body")


@dataclass(frozen=True)
class DartOptions:
    """Options of the DART closed loop.

    Attributes
    ----------
    physics : PhysicsOptions
        Physics time step and collision detector.
    swing_height : float
        Swing-foot apex, m.
    midrange_source : str or None
        ``"observer"``, ``"oracle"`` (the true w) or ``"zero"``; ``None`` takes the
        scenario's (push: observer, ramps: zero).
    feedback : str
        The state IS-MPC is fed at every tick: ``"estimate"`` (default: the CoM position
        and velocity of the :class:`~ismpc_edu.sim.state_observer.StateObserver`, the ZMP
        state its own last commanded ZMP; the
        :class:`~ismpc_edu.dart.stabilizer.Stabilizer` keeps the CoM reference of the
        kinematic layer and answers for commanded vs measured ZMP), ``"blend"`` (the
        prediction model's state pulled towards the measured CoM, CoM velocity and ZMP
        with ``blend_gains``, the authors' "quasi-closed loop"), ``"observer"`` (the whole
        observer estimate, its ZMP included), ``"measured"`` (the noisy measurements
        themselves) or ``"model"`` (the prediction model's own roll-out, the open loop of
        earlier versions, for comparison only).  Measured outcomes:
        ``python -m ismpc_edu.dart.outcomes`` and ``robots/README.md``.
    blend_gains : (3,) floats
        Gains on ``(x_c, xdot_c, x_z)`` of ``"blend"``, in [0, 1].
    wholebody : str
        ``"admittance"`` (default): the CoM reference integrates the LIP (9) with the
        observer's ``w_hat``: the whole-body layer lets the CoM yield to the estimated
        external force (a CoM admittance of mass m), so the contact ZMP stays where IS-MPC
        puts it and the disturbance moves the CoM, as on a torque-controlled robot.
        ``"stiff"``: it integrates the prediction model, Eq. (16) with ``w_m`` (robust) or
        Eq. (4) (nominal): the CoM follows the model and a disturbance not in ``w_m``
        only moves the measured ZMP (by ``(w - w_m) / eta^2``).
    sensor_noise : SensorNoise or None
        Measurement noise (default :class:`~ismpc_edu.dart.sensing.SensorNoise`;
        ``SensorNoise.clean()`` for none).
    noise_seed : int or None
        Seed of the noise (None: the scenario seed).
    observer : StateObserverParams or None
        Observer noise intensities (default:
        :class:`~ismpc_edu.sim.state_observer.StateObserverParams`).
    observer_model : str
        ``"whole_body"`` (default): the acceleration the LIP leaves out, measured on the
        robot (normal contact force, CoM height, centroidal angular momentum:
        :mod:`ismpc_edu.dart.centroidal`), is a known input of the observer, so ``w_hat``
        estimates the external part (push, slope).  ``"lip"``: the observer's model is
        the LIP (9), so ``w_hat`` estimates all that the LIP does not explain (the swing
        leg's reaction included: about +-0.5 m/s^2 at each step).  Measured outcomes in
        ``robots/README.md`` ("Observer options on the ramps").
    record_joints : bool
        Keep joint positions and velocities in ``result.extra["q"]`` / ``["dq"]``.
    stop_on_fall : bool
        End the run at the first fall event (else go on for the full duration).
    walker : str
        ``"blind"`` (default, :class:`~ismpc_edu.dart.blind_walker.BlindWalker`: plans
        flat, lands by contact, LIP in the support-sole frame) or ``"terrain"`` (the
        earlier :class:`~ismpc_edu.dart.walker.DartWalker`, whose footsteps and CoM height
        follow the terrain: it reads the terrain, for comparison only).
    blind : BlindOptions or None
        Touch-down, compliance and frame settings of the blind walker (default
        :class:`~ismpc_edu.dart.blind_walker.BlindOptions`).
    midrange_rate : float or None
        Largest change of ``w_m`` per control tick, m/s^2 (None: no limit).  With it,
        ``w_m^k = w_m^{k-1} + clip(w_hat^k - w_m^{k-1}, -midrange_rate, midrange_rate)``:
        the mid-range of Eq. (11) then obeys (12) with a known jump bound, which the
        certified configuration (:mod:`ismpc_edu.dart.certification`) counts in its r.
    reference_w : str
        The disturbance the ``"admittance"`` reference integrates: ``"w_hat"`` (default,
        the observer's estimate) or ``"w_m"`` (the mid-range IS-MPC is given, so that the
        model carried to the next tick sees no ``w_hat - w_m``).
    stabilizer : StabilizerGains
        Gains of the stabilizer of ``feedback="estimate"`` (DCM feedback, foot damping,
        foot force difference; :mod:`ismpc_edu.dart.stabilizer`, with their derivations
        and the measured choice of the defaults).
    """

    physics: PhysicsOptions = PhysicsOptions()
    swing_height: float = 0.02
    midrange_source: str | None = None
    feedback: str = "estimate"
    blend_gains: tuple[float, float, float] = (0.1, 0.1, 0.1)
    wholebody: str = "admittance"
    sensor_noise: SensorNoise | None = SensorNoise()
    noise_seed: int | None = None
    observer: StateObserverParams | None = None
    observer_model: str = "whole_body"
    record_joints: bool = True
    stop_on_fall: bool = True
    walker: str = "blind"
    blind: BlindOptions | None = None
    midrange_rate: float | None = None
    reference_w: str = "w_hat"
    stabilizer: StabilizerGains = StabilizerGains()

    def __post_init__(self) -> None:
        if self.reference_w not in ("w_hat", "w_m"):
            raise ParameterError(f"reference_w must be 'w_hat' or 'w_m', "
                                 f"got {self.reference_w!r}")
        if self.midrange_rate is not None:
            check_range("midrange_rate", self.midrange_rate, 0.0, 100.0, unit="m/s^2")
        if self.midrange_source is not None and self.midrange_source not in MIDRANGE_SOURCES:
            raise ParameterError(f"midrange_source must be one of {MIDRANGE_SOURCES}, "
                                 f"got {self.midrange_source!r}")
        if self.feedback not in FEEDBACKS:
            raise ParameterError(f"feedback must be one of {FEEDBACKS}, got {self.feedback!r}")
        if self.wholebody not in WHOLEBODY:
            raise ParameterError(f"wholebody must be one of {WHOLEBODY}, "
                                 f"got {self.wholebody!r}")
        if len(self.blend_gains) != 3 or not all(0.0 <= g <= 1.0 for g in self.blend_gains):
            raise ParameterError(f"blend_gains must be 3 numbers in [0, 1], "
                                 f"got {self.blend_gains!r}")
        if self.observer_model not in OBSERVER_MODELS:
            raise ParameterError(f"observer_model must be one of {OBSERVER_MODELS}, "
                                 f"got {self.observer_model!r}")
        if self.walker not in ("blind", "terrain"):
            raise ParameterError(f"walker must be 'blind' or 'terrain', got {self.walker!r}")
        check_range("swing_height", self.swing_height, 0.0, 0.2, unit="m")


def check_dart_gait(gait: GaitParams) -> None:
    """Raise :class:`ParameterError` if the gait's CoM height is out of the model's reach."""
    if gait.com_height > 0.27:
        raise ParameterError(
            f"com_height {gait.com_height} m is not reachable by the NAO model "
            f"(straight legs: 0.278 m); use about {DEFAULT_WALKING_HEIGHT} m")
