"""Type stubs of jounce: vehicle ride and vibration analysis (the jounce library's studies).

Quantities (``Q``) are numbers in SI units or strings with a unit (``"72 km/h"``,
``"4.5 m"``, ``"50 mm"``, ``"1 kHz"``). Arrays (``ArrayLike``) are anything numpy reads as
a 1-D float array. Results are :class:`Result` objects: ``r["key"]`` reads the CLI's JSON with
number lists as numpy arrays, ``r.to_dict()`` is that JSON, ``r.to_pandas()`` its main table.
"""

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Q = Union[float, int, str]
"""A quantity: a number in SI or a string with a unit."""
ArrayLike = npt.ArrayLike
Names = Union[str, Sequence[str], None]
"""One channel name or several."""
Vary = Union[str, Mapping[str, Sequence[Union[float, str]]], None]
"""A parameter family: ``"susp_f.damping=1000,2000"`` or ``{"damping-ratio": [0.1, 0.3]}``."""
ProfileLike = Union[
    str,
    os.PathLike,
    Tuple[ArrayLike, ArrayLike],
    Tuple[ArrayLike, ArrayLike, ArrayLike],
    Tuple[ArrayLike, Mapping[str, ArrayLike]],
]
"""A road profile: a file name, ``"sample:NAME"``, ``(x, z)``, ``(x, z_left, z_right)`` or
``(x, {label: z})`` in metres."""

__version__: str

class JounceError(Exception):
    """An analysis that cannot give a trustworthy answer (no equilibrium, unstable step, …)."""

    message: str

class ModelError(JounceError, ValueError):
    """An invalid model: ``str(e)`` is the CLI's ``file:line:col: error: …`` with a caret."""

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    reason: str
    help: Optional[str]

class DataError(JounceError, ValueError):
    """A malformed profile, recording or spectrum table (``file:line: error: …``)."""

    file: Optional[str]
    line: Optional[int]
    reason: str
    help: Optional[str]

class Table:
    """One table: columns by name (units in the names, as in the CLI's CSV)."""

    name: str
    description: str
    columns: Dict[str, Union[np.ndarray, List[str]]]
    units: Dict[str, str]
    labels: Dict[str, str]
    optional: set
    def __getitem__(self, column: str) -> Union[np.ndarray, List[str]]: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
    def keys(self) -> Any: ...
    def to_pandas(self) -> Any:
        """A pandas.DataFrame; ``df.attrs["units"]`` maps columns to units."""

class Result:
    """A study's result: the CLI's JSON, the library's tables, numpy arrays."""

    study: str
    def json(self) -> str:
        """The CLI's JSON text (``jounce … --format json``)."""
    def to_dict(self) -> Any:
        """The CLI's JSON as Python objects."""
    @property
    def tables(self) -> List[Table]: ...
    def table(self, name: Optional[str] = None) -> Table: ...
    def to_pandas(self, table: Optional[str] = None) -> Any:
        """The main table (or ``table``) as a pandas.DataFrame."""
    def keys(self) -> Any: ...
    def __getitem__(self, key: Union[str, int]) -> Any: ...
    def __getattr__(self, key: str) -> Any: ...
    def __contains__(self, key: str) -> bool: ...
    def __len__(self) -> int: ...

class Frf(Result):
    """A frequency response (curves × frequencies)."""

    @property
    def frequency_hz(self) -> np.ndarray:
        """Frequencies, Hz."""
    @property
    def names(self) -> List[str]:
        """Curve names (channel, with ``KEY=value`` in a family)."""
    @property
    def units(self) -> List[str]:
        """Curve units (output per input unit)."""
    @property
    def response(self) -> np.ndarray:
        """Complex response, (curves, frequencies)."""
    @property
    def real(self) -> np.ndarray: ...
    @property
    def imag(self) -> np.ndarray: ...
    @property
    def magnitude(self) -> np.ndarray: ...
    @property
    def phase_deg(self) -> np.ndarray: ...
    def curve(self, name: str) -> Dict[str, Any]: ...
    def __getitem__(self, key: str) -> Any:
        """A curve's complex response by name, else the JSON's key."""

class Simulation(Result):
    """A time-domain simulation: series by channel, statistics, comfort, events."""

    @property
    def time(self) -> np.ndarray:
        """Sample times, s."""
    @property
    def channels(self) -> List[str]: ...
    @property
    def statistics(self) -> Table: ...
    def series(self, channel: str, variant: Optional[str] = None) -> np.ndarray: ...
    def __getitem__(self, key: str) -> Any:
        """A channel's series (``{variant: series}`` in a family), else the JSON's key."""

class Modes(Result):
    """Modal analysis."""

    @property
    def dofs(self) -> List[str]: ...
    @property
    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies, Hz."""
    @property
    def damped_hz(self) -> np.ndarray: ...
    @property
    def damping_ratio(self) -> np.ndarray: ...
    @property
    def shapes(self) -> np.ndarray:
        """Undamped mode shapes, DOFs × modes."""
    @property
    def kinds(self) -> List[str]: ...

class Matrices(Result):
    """``M q̈ + C q̇ + K q = Ku w + Cu ẇ`` and ``x' = A x + B u`` (x = [q; q̇], u = [w; ẇ])."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Ku: np.ndarray
    Cu: np.ndarray
    A: np.ndarray
    B: np.ndarray
    @property
    def dofs(self) -> List[str]: ...
    @property
    def states(self) -> List[str]: ...
    @property
    def inputs(self) -> List[str]: ...
    def output_rows(self, names: Sequence[str]) -> Tuple[np.ndarray, np.ndarray]:
        """``(Cy, Dy)`` with ``y = Cy x + Dy u`` for these channels."""

class SpeedSweep(Result):
    """Steady-state response to a sinusoidal road swept through speed."""

class Profile(Result):
    """A road profile (synthesised or a shape)."""

    def as_profile(self) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
        """``(x, {track: z})``, the input form of the profile studies."""

class Model:
    """A vehicle model (immutable; edits return a new model)."""

    @staticmethod
    def from_toml(path_or_text: Union[str, os.PathLike], name: Optional[str] = None) -> "Model":
        """A model from a TOML file (path) or TOML text. Raises ModelError."""
    @staticmethod
    def preset(name: str) -> "Model":
        """A built-in preset (see ``presets()``)."""
    @staticmethod
    def load(model: str) -> "Model":
        """A model file, or a preset of that name (the CLI's MODEL argument)."""
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str:
        """File, ``preset:NAME`` or ``<string>``: how errors name the model."""
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> Optional[str]:
        """The TOML text (None for an edited model)."""
    @property
    def dofs(self) -> List[str]: ...
    @property
    def bodies(self) -> List[str]: ...
    @property
    def elements(self) -> List[str]: ...
    @property
    def contacts(self) -> List[str]: ...
    @property
    def is_nonlinear(self) -> bool: ...
    def summary(self) -> Dict[str, int]:
        """Counts of bodies, DOFs, contacts, elements, channels (``jounce check``)."""
    def channels(self) -> Result:
        """Output channels with units (``jounce channels``)."""
    def matrices(self) -> Matrices:
        """M, C, K, Ku, Cu, A, B and channel rows (``jounce matrices``)."""
    def modes(self) -> Modes:
        """Natural frequencies, damping, shapes, corner estimates (``jounce modes``)."""
    def frf(
        self,
        outputs: Names = None,
        *,
        input: str = "road",
        speed: Optional[Q] = None,
        wavelength: Optional[Q] = None,
        tracks: str = "in-phase",
        gains: Names = None,
        frequencies: Optional[ArrayLike] = None,
        band: Optional[Tuple[Q, Q]] = None,
        points: int = 500,
        spacing: str = "log",
        form: str = "as-named",
        method: str = "auto",
        vary: Vary = None,
    ) -> Frf:
        """Frequency response (``jounce frf``).

        outputs: channels (default every DOF); input: ``road``, ``road:CONTACT`` or
        ``force:BODY[.POINT][:x|y|z]``; speed (road at a speed, wheelbase delay) or wavelength
        (sinusoidal road swept through speed); tracks: in-phase, anti-phase, left, right;
        gains: named ride gains per corner (isolation, travel, tire-load, …); frequencies
        (Hz) or band=(from, to) × points × spacing ("log"/"lin"; default 0.1–30 Hz, 500,
        log); form: as-named, velocity, acceleration; method: auto, modal, direct; vary: a
        parameter family (curves named ``channel [KEY=value]``).
        """
    def sweep_speed(
        self,
        outputs: Names = None,
        *,
        wavelength: Optional[Q] = None,
        amplitude: Optional[Q] = None,
        speeds: Optional[Tuple[Q, Q]] = None,
        points: int = 200,
        tracks: str = "in-phase",
    ) -> SpeedSweep:
        """Sinusoidal road (default 4.5 m, 50 mm) swept through speeds (default 1–200 km/h)."""
    def random(
        self,
        road: str,
        speed: Q,
        outputs: Names = None,
        *,
        tracks: str = "independent",
        band: Optional[Tuple[Q, Q]] = None,
        points: int = 4000,
    ) -> Result:
        """RMS and PSD on a random road (``iso8608:C``, ``table:FILE``) at a speed."""
    def simulate(
        self,
        *,
        duration: Q,
        road: Optional[Union[str, ProfileLike]] = None,
        speed: Optional[Q] = None,
        outputs: Names = None,
        road_right: Optional[Union[str, ProfileLike]] = None,
        right_scale: Optional[float] = None,
        start: Optional[Q] = None,
        seed: int = 1,
        tracks: str = "independent",
        forces: Names = None,
        method: str = "auto",
        dt: Optional[Q] = None,
        output_dt: Optional[Q] = None,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        max_step: Optional[Q] = None,
        initial: Names = None,
        settling_band: float = 0.02,
        comfort: bool = False,
        weighting: Optional[str] = None,
        comfort_skip: Optional[Q] = None,
        vary: Vary = None,
    ) -> Simulation:
        """Time-domain simulation (``jounce simulate``): road ``iso8608:C``, ``sine:…``,
        ``bump:…``, ``file:PROFILE`` or profile arrays; speed a number or text such as
        ``"20..30m/s"``; forces like ``body:pulse:…``; method auto, exact, rk4, dopri5,
        central."""
    def comfort(
        self,
        channels: Names,
        *,
        road: str,
        speed: Union[Q, Sequence[Q]],
        points: int = 200,
        weighting: Optional[str] = None,
    ) -> Result:
        """ISO 2631-1 comfort of acceleration channels on a sine or random road at speeds
        (``"40km/h..120km/h"`` in ``points`` steps, one speed, or a list)."""
    def statics(self) -> Result:
        """Static equilibrium under gravity (``jounce statics``)."""
    def element_curve(
        self,
        element: str,
        *,
        vs: str = "deflection",
        range: Optional[Tuple[Q, Q]] = None,
        points: int = 201,
    ) -> Result:
        """An element's force vs deflection or vs rate (``jounce element-curve``)."""
    def with_params(self, params: Mapping[str, Union[float, str]]) -> "Model":
        """This model with parameters set (``{"susp_f.damping": 1500}``), re-assembled."""
    def with_param(self, path: str, value: Union[float, str]) -> "Model": ...
    def with_name(self, name: str) -> "Model": ...
    def variants(self, vary: Vary) -> List[Tuple[str, "Model"]]:
        """One model per value of a family, labelled ``KEY=value``."""

def preset(name: str) -> Model:
    """A built-in preset model."""

def load(model: str) -> Model:
    """A model file or preset (the CLI's MODEL argument)."""

def presets() -> Result:
    """The built-in presets (``jounce presets``)."""

def preset_source(name: str) -> str:
    """A preset's TOML (``jounce show``)."""

def quantity(text: str, dimension: str) -> float:
    """A quantity in SI: ``quantity("72 km/h", "speed") == 20.0``."""

def samples() -> List[Tuple[str, str]]:
    """The bundled measured profiles (``sample:NAME``) with descriptions."""

def comfort(
    signal: Union[ArrayLike, Mapping[str, ArrayLike], str, os.PathLike],
    fs: Optional[Q] = None,
    *,
    axis: Optional[str] = None,
    axes: Optional[Sequence[str]] = None,
    time: Optional[ArrayLike] = None,
    weighting: Optional[str] = None,
    unit: str = "m/s2",
    tau: float = 1.0,
    skip: float = 0.0,
    exposure: Optional[Q] = None,
    posture: str = "seated",
    spectra: bool = True,
) -> Result:
    """ISO 2631-1 metrics (a_w, VDV, MTVV, crest factor, health and comfort guidance) of a
    recording: a 1-D array (``axis``, default z), samples × axes (``axes``), a dict
    ``{axis: array}`` or a file; ``fs`` or a ``time`` array gives the sample rate.
    ``spectra=False`` leaves out the one-third-octave bands (same metrics, less work)."""

def weighting(name: str, frequencies: Optional[ArrayLike] = None, fs: Optional[Q] = None) -> Result:
    """A frequency weighting (wk, wd, wf, wc, we, wj, wb, wm): magnitude, phase, digital SOS."""

def road_synth(
    psd: str,
    length: Q,
    *,
    dx: Optional[Q] = None,
    seed: int = 1,
    tracks: str = "independent",
    band: Tuple[float, float] = (0.011, 2.83),
    method: str = "fft",
) -> Profile:
    """A synthetic two-track road of a spectrum (``jounce road synth``)."""

def road_shape(shape: str, length: Q, *, dx: Optional[Q] = None) -> Profile:
    """A deterministic road shape (``jounce road shape``)."""

def road_psd(profile: ProfileLike, *, resample: Optional[Q] = None, segment: Optional[int] = None) -> Result:
    """Welch PSD of a profile (``jounce road psd``)."""

def road_classify(profile: ProfileLike, *, resample: Optional[Q] = None) -> Result:
    """ISO 8608 class of a profile (``jounce road classify``)."""

def iri(profile: ProfileLike, *, segment: Optional[Q] = None, resample: Optional[Q] = None) -> Result:
    """International Roughness Index (``jounce road iri``), per segment if given."""
