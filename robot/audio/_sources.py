"""Sound sources and their per-episode constants: the drill motor, the robot's joint motors, room.

Each source has frozen per-episode *parameters* (drawn from a seeded numpy Generator, so the
classifier meets many motors and rooms, never one frequency) and a mutable *voice* that renders
consecutive blocks of mono sound pressure [Pa, at 1 m from the source] with phases, filter
states and motor speed carried across blocks, so blocks join without clicks.

Drill physics (a cordless drill's brushed DC motor behind a planetary gearbox):

- the motor turns at ``f_m = rpm * GEAR_RATIO / 60`` Hz and follows the commanded speed with a
  first-order lag (spin-up time constant ``tau_s``); a biting bit drops the speed by
  ``droop * load`` and adds cutting chatter (a few-Hz random speed wobble);
- motor orders ``k * f_m`` (k = 1..16) with an episode-random envelope, the armature's slot
  orders (multiples of ``slots``) louder: torque ripple;
- gear whine at the mesh order ``mesh_order * f_m``, louder with torque (load);
- brush/commutator noise: band-pass noise modulated at the commutation rate ``slots * f_m``;
- cutting noise (low-passed broadband) proportional to load;
- the chuck's runout modulates everything once per chuck revolution.

Joint motors: each joint's motor spins at ``ratio * |qd| / 2π`` rev/s and hums at its
electrical frequency (pole pairs × rev/s) and twice that, loudness ∝ speed.

Room: a coloured (one-pole low-passed plus white) diffuse noise, partly coherent between the
two microphones, and a ventilation fan's blade-pass hum at an episode-random frequency.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter

from ._bands import GEAR_RATIO, NOMINAL_MAX_RPM

FloatArray = NDArray[np.float64]
N_ORDERS = 16  # motor orders rendered (16 × 470 Hz stays under 8 kHz)
# Joint groups and where their motors sit (names of World sites/bodies read by WorldMicrophones).
N_JOINTS = 19  # ROBOT_JOINTS: 7 arm, 8 hand, 4 neck
JOINT_GROUPS: tuple[tuple[str, slice], ...] = (
    ("shoulder", slice(0, 4)),  # the WAM's J1–J4 motors live in its shoulder housing
    ("wrist", slice(4, 7)),  # J5–J7 motors in the forearm/wrist
    ("hand", slice(7, 15)),  # the hand's motors in the palm
    ("neck", slice(15, 19)),  # neck servos, right under the microphones
)


def _one_pole_unit_gain(a: float) -> float:
    """Gain making y[n] = a y[n-1] + (1-a) x[n] of unit white noise x unit-rms."""
    return float(np.sqrt((1.0 + a) / (1.0 - a)))


@dataclass(frozen=True)
class DrillParams:
    """One episode's drill: motor constants and loudness."""

    max_rpm: float  # no-load chuck speed at full trigger
    order_amps: FloatArray  # relative amplitude of motor orders 1..N_ORDERS (rms-normalised)
    order_phases_rad: FloatArray
    slots: int  # armature slots: commutation rate and louder slot orders
    mesh_order: float  # gear mesh frequency over motor frequency
    whine_rel: float  # gear whine amplitude relative to the orders at full torque
    brush_centre_hz: float
    brush_q: float
    brush_rel: float  # brush noise rms relative to the orders
    droop: float  # fractional speed drop at full load
    chatter: float  # rms fractional speed wobble at full load
    level_pa: float  # rms pressure at 1 m, full speed, no load
    tau_s: float  # spin-up time constant

    @staticmethod
    def draw(rng: np.random.Generator) -> DrillParams:
        k = np.arange(1, N_ORDERS + 1, dtype=float)
        slots = int(rng.choice([5, 7, 9]))
        amps = k ** -rng.uniform(0.5, 1.1) * rng.uniform(0.4, 1.6, N_ORDERS)
        amps[slots - 1 :: slots] *= rng.uniform(1.5, 3.0)
        amps /= np.sqrt(np.sum(amps**2))
        return DrillParams(
            max_rpm=NOMINAL_MAX_RPM * rng.uniform(0.925, 1.075),
            order_amps=amps,
            order_phases_rad=rng.uniform(0.0, 2 * np.pi, N_ORDERS),
            slots=slots,
            mesh_order=rng.uniform(7.0, 11.0),
            whine_rel=rng.uniform(0.15, 0.5),
            brush_centre_hz=rng.uniform(2500.0, 6000.0),
            brush_q=rng.uniform(0.7, 2.0),
            brush_rel=rng.uniform(0.2, 0.6),
            droop=rng.uniform(0.06, 0.12),
            chatter=rng.uniform(0.005, 0.015),
            level_pa=10 ** (rng.uniform(84.0, 92.0) / 20.0) * 2e-5,
            tau_s=rng.uniform(0.08, 0.2),
        )


class DrillVoice:
    """The drill's rendering state: motor speed, shaft phase, filter states."""

    def __init__(self, p: DrillParams, fs: int, rng: np.random.Generator) -> None:
        self.p, self.fs, self.rng = p, fs, rng
        self.rpm: float | None = None  # actual chuck speed; None until the first block
        self.phase_cyc = 0.0  # motor shaft phase in revolutions, mod 1
        self.chuck_cyc = 0.0
        self.mesh_cyc = 0.0  # own accumulator: a non-integer order of a mod-1 phase would jump
        w0 = 2 * np.pi * p.brush_centre_hz / fs  # RBJ band-pass biquad (0 dB peak)
        alpha = np.sin(w0) / (2 * p.brush_q)
        a0 = 1 + alpha
        self._bp_b = np.array([alpha, 0.0, -alpha]) / a0
        self._bp_a = np.array([1.0, -2 * np.cos(w0) / a0, (1 - alpha) / a0])
        self._bp_zi = np.zeros(2)
        # band-pass of unit white noise has rms sqrt(bandwidth share): normalise to unit rms
        self._bp_gain = 1.0 / np.sqrt(alpha / a0)
        self._chat_a = np.exp(-2 * np.pi * 4.0 / fs)  # ~4 Hz chatter
        self._chat_zi = np.zeros(1)
        self._cut_a = np.exp(-2 * np.pi * 800.0 / fs)  # cutting noise below ~800 Hz
        self._cut_zi = np.zeros(1)

    def render(self, n: int, target_rpm: float, load: float) -> FloatArray:
        p, fs = self.p, self.fs
        goal = target_rpm * (1.0 - p.droop * load)
        if self.rpm is None:
            self.rpm = goal  # a scene that starts with the drill running starts at speed
        decay = np.exp(-np.arange(1, n + 1) / (p.tau_s * fs))
        rpm = goal + (self.rpm - goal) * decay
        self.rpm = float(rpm[-1])
        white = self.rng.standard_normal((n, 3)).T  # sample-major: blocks can split anywhere
        chat, self._chat_zi = lfilter(
            [1 - self._chat_a], [1, -self._chat_a], white[0], zi=self._chat_zi
        )
        rpm = rpm * (1.0 + p.chatter * load * _one_pole_unit_gain(self._chat_a) * chat)
        if self.rpm < 1.0 and goal < 1.0:
            return np.zeros(n)  # stopped: the noise draws above keep the stream's RNG in step
        f_m = rpm * (GEAR_RATIO / 60.0)
        phase = self.phase_cyc + np.cumsum(f_m) / fs
        chuck = self.chuck_cyc + np.cumsum(rpm / 60.0) / fs
        mesh = self.mesh_cyc + np.cumsum(p.mesh_order * f_m) / fs
        self.phase_cyc = float(phase[-1] % 1.0)
        self.chuck_cyc = float(chuck[-1] % 1.0)
        self.mesh_cyc = float(mesh[-1] % 1.0)
        speed = np.maximum(rpm, 0.0) / p.max_rpm
        # Motor orders by Horner's rule in z = e^{i2πφ}: one complex exp instead of 16 sines.
        z = np.exp(2j * np.pi * (phase % 1.0))
        c = p.order_amps * np.exp(1j * p.order_phases_rad)
        acc = np.full(n, c[-1], dtype=complex)
        for ck in c[-2::-1]:
            acc = acc * z + ck
        orders = np.sqrt(2.0) * np.imag(acc * z)
        whine = np.sqrt(2.0) * np.sin(2 * np.pi * (mesh % 1.0))
        brush, self._bp_zi = lfilter(self._bp_b, self._bp_a, white[1], zi=self._bp_zi)
        brush *= self._bp_gain * (1.0 + 0.6 * np.sin(2 * np.pi * ((p.slots * phase) % 1.0)))
        cut, self._cut_zi = lfilter([1 - self._cut_a], [1, -self._cut_a], white[2], zi=self._cut_zi)
        cut *= _one_pole_unit_gain(self._cut_a)
        runout = 1.0 + 0.08 * np.sin(2 * np.pi * chuck)
        level = p.level_pa * runout
        return level * (
            speed**1.2 * orders
            + p.whine_rel * speed * (0.3 + load) * whine
            + p.brush_rel * np.sqrt(speed) * (0.7 + 0.5 * load) * brush
            + 0.4 * load * speed * cut
        )


@dataclass(frozen=True)
class JointMotorParams:
    """One episode's joint motors: gear ratios, pole pairs and loudness per joint speed."""

    ratio: FloatArray  # motor revolutions per joint revolution, per joint
    pole_pairs: FloatArray
    level_pa: FloatArray  # rms at 1 m at 1 rad/s joint speed, per joint
    second_rel: float  # second electrical harmonic relative to the first

    @staticmethod
    def draw(rng: np.random.Generator) -> JointMotorParams:
        ratio = np.concatenate(
            [
                np.array([42.0, 28.0, 28.0, 18.0, 10.0, 10.0, 14.0]),  # WAM-like cable drives
                np.full(8, 120.0),  # hand worm gears
                np.array([60.0, 60.0, 40.0, 60.0]),  # neck servos
            ]
        ) * rng.uniform(0.9, 1.1, N_JOINTS)
        level_db = np.concatenate([np.full(7, 58.0), np.full(8, 50.0), np.full(4, 52.0)])
        level_db += rng.uniform(-4.0, 4.0, N_JOINTS)
        return JointMotorParams(
            ratio=ratio,
            pole_pairs=rng.choice([2.0, 3.0, 4.0], N_JOINTS),
            level_pa=10 ** (level_db / 20.0) * 2e-5,
            second_rel=rng.uniform(0.2, 0.6),
        )


class JointMotorVoice:
    """Joint motors' hum, one mono signal per motor group (JOINT_GROUPS)."""

    def __init__(self, p: JointMotorParams, fs: int) -> None:
        self.p, self.fs = p, fs
        self.phase_cyc = np.zeros(N_JOINTS)  # electrical phase, revolutions mod 1
        self.qd_rad_s: FloatArray | None = None

    def render(self, n: int, qd_rad_s: FloatArray) -> FloatArray:
        """(len(JOINT_GROUPS), n) pressure; speeds ramp from the last block's to `qd_rad_s`."""
        p, fs = self.p, self.fs
        start = qd_rad_s if self.qd_rad_s is None else self.qd_rad_s
        self.qd_rad_s = qd_rad_s.copy()
        out = np.zeros((len(JOINT_GROUPS), n))
        ramp = np.arange(1, n + 1) / n
        for g, (_name, sl) in enumerate(JOINT_GROUPS):
            for j in range(sl.start, sl.stop):
                s0, s1 = abs(start[j]), abs(qd_rad_s[j])
                f_e = p.pole_pairs[j] * p.ratio[j] / (2 * np.pi)  # Hz per rad/s
                if max(s0, s1) < 1e-4:
                    continue  # inaudible; the phase can stand still as the motor nearly does
                speed = s0 + (s1 - s0) * ramp
                phase = self.phase_cyc[j] + np.cumsum(f_e * speed) / fs
                self.phase_cyc[j] = phase[-1] % 1.0
                ph = 2 * np.pi * (phase % 1.0)
                hum = np.sin(ph) + p.second_rel * np.sin(2 * ph)
                out[g] += p.level_pa[j] * np.sqrt(2.0) * speed * hum
        return out


@dataclass(frozen=True)
class RoomParams:
    """One episode's room: noise level and colour, inter-mic coherence, ventilation hum."""

    level_pa: float  # rms of the diffuse noise at the microphones
    pole: float  # one-pole low-pass coefficient: the noise colour (closer to 1 = darker)
    white_mix: float  # share of white noise mixed in
    coherence: float  # share of noise common to both microphones
    vent_hz: float  # fan blade-pass frequency
    vent_pa: float  # fan hum rms at the microphones

    @staticmethod
    def draw(rng: np.random.Generator) -> RoomParams:
        return RoomParams(
            level_pa=10 ** (rng.uniform(35.0, 50.0) / 20.0) * 2e-5,
            pole=float(np.exp(-2 * np.pi * rng.uniform(80.0, 1500.0) / 44100.0)),
            white_mix=rng.uniform(0.05, 0.4),
            coherence=rng.uniform(0.2, 0.8),
            vent_hz=rng.uniform(40.0, 140.0),
            vent_pa=10 ** (rng.uniform(25.0, 40.0) / 20.0) * 2e-5,
        )


class RoomVoice:
    """Diffuse room noise straight at the two microphones (no geometry: it comes from all round)."""

    def __init__(self, p: RoomParams, fs: int, rng: np.random.Generator) -> None:
        self.p, self.fs, self.rng = p, fs, rng
        self._zi = np.zeros((3, 1))
        self.vent_cyc = 0.0

    def render(self, n: int) -> FloatArray:
        p = self.p
        white = self.rng.standard_normal((n, 3)).T  # common, left, right; sample-major
        low, self._zi = lfilter([1 - p.pole], [1, -p.pole], white, axis=1, zi=self._zi)
        coloured = (1 - p.white_mix) * low * _one_pole_unit_gain(p.pole) + p.white_mix * white
        coloured /= np.hypot(1 - p.white_mix, p.white_mix)
        ch = np.sqrt(p.coherence) * coloured[0] + np.sqrt(1 - p.coherence) * coloured[1:]
        phase = self.vent_cyc + np.arange(1, n + 1) * (p.vent_hz / self.fs)
        self.vent_cyc = float(phase[-1] % 1.0)
        ph = 2 * np.pi * (phase % 1.0)
        vent = p.vent_pa * (np.sin(ph) + 0.5 * np.sin(2 * ph + 1.0)) / np.sqrt(0.625)
        return (p.level_pa * ch + vent).T
