# Type stubs of modalkit: editors complete the functions and the results' fields (the
# command's JSON field names). Numeric arrays are float64 numpy arrays.
from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._modalkit import AnalysisError as AnalysisError
from ._modalkit import InputError as InputError
from ._modalkit import ModalkitError as ModalkitError
from ._modalkit import OutputError as OutputError
from ._modalkit import SettingError as SettingError

__version__: str
F64 = npt.NDArray[np.float64]

class ModalkitWarning(UserWarning):
    code: str
    message: str
    def __init__(self, code: str, message: str) -> None: ...

class Result:
    schema_version: int
    command: str
    modalkit_version: str
    settings: Dict[str, Any]
    warnings: List[Dict[str, str]]
    def __init__(self, doc: Dict[str, Any], native: Any = ..., source: Optional[str] = ...) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def summary(self) -> str: ...

class PsdResult(Result):
    frequency_hz: F64
    psd: F64
    channels: List[Dict[str, Any]]
    unit: str
    sample_rate_hz: float
    samples: int
    duration_s: float
    averages: int
    df_hz: float
    enbw_hz: float

class CsdResult(PsdResult):
    csd: npt.NDArray[np.complex128]
    coherence: F64
    cross: List[Dict[str, Any]]

class CoherenceResult(CsdResult): ...

class SpectrogramResult(Result):
    channel: str
    unit: str
    time_s: F64
    frequency_hz: F64
    power: F64
    sample_rate_hz: float
    samples: int

class AutocorrResult(Result):
    lag_s: F64
    autocorrelation: F64
    unit: str
    samples: int
    channels: List[Dict[str, Any]]

class CheckResult(Result):
    status: str
    findings: List[Dict[str, Any]]
    measures: List[Dict[str, Any]]
    channels: List[str]
    sample_rate_hz: float
    nyquist_hz: float

class AliasResult(Result):
    tones: List[Dict[str, Any]]
    quantization: Optional[Dict[str, Any]]

class DampingResult(Result):
    channel: str
    unit: str
    natural_frequency_hz: float
    damped_frequency_hz: float
    log_decrement: float
    zeta: float
    zeta_ci95: F64
    fit_r2: float
    method: str
    estimate: str
    time_fit: Optional[Dict[str, Any]]
    peaks_used: List[Dict[str, Any]]
    window_s: F64
    decay_rate_per_s: float
    noise_rms: float
    log_decrement_n_peak: Optional[Dict[str, Any]]
    envelope: Optional[Dict[str, Any]]
    half_power: Optional[Dict[str, Any]]
    amplitude_dependence: Optional[Dict[str, Any]]
    band: Optional[Dict[str, Any]]
    modes_seen: List[Dict[str, Any]]
    analysed_mode_hz: float
    exponential_window: Optional[Dict[str, Any]]
    fit: Dict[str, Any]
    damping_coefficient: float
    damping_coefficient_detail: Dict[str, Any]
    modes: List[Dict[str, Any]]

class OmaResult(Result):
    method: str
    modes: List[Dict[str, Any]]
    candidates: List[Dict[str, Any]]
    outputs: List[str]
    sample_rate_hz: float
    samples: int
    duration_s: float

class FrfResult(Result):
    frequency_hz: F64
    frf: List[Dict[str, Any]]
    hits: List[Dict[str, Any]]
    hits_accepted: int
    averages: int
    estimator: str
    excitation: str
    df_hz: float
    input_channel: Dict[str, str]
    exponential_window: Optional[Dict[str, Any]]
    coherence_informative: bool
    h1: npt.NDArray[np.complex128]
    h2: npt.NDArray[np.complex128]
    coherence: F64

class ModesResult(Result):
    modes: List[Dict[str, Any]]
    candidates: List[Dict[str, Any]]
    mac: F64
    outputs: List[str]
    averages: int
    mains: List[Dict[str, Any]]
    rejected: List[Dict[str, Any]]
    df_hz: float
    estimator: str
    comparison: Optional[List[Dict[str, Any]]]
    fit_error: List[Dict[str, Any]]
    stabilization: Dict[str, Any]

class ReportResult(Result):
    input: List[Dict[str, str]]
    notes: List[Dict[str, str]]
    plan: List[Dict[str, Any]]
    recordings: List[Dict[str, Any]]
    frf: Dict[str, Any]
    modes: Dict[str, Any]
    lscf: Dict[str, Any]
    out_dir: Optional[str]

class Recording:
    fs: float
    channels: List[str]
    units: List[str]
    data: F64
    metadata: List[Tuple[str, str]]
    format: str
    path: str
    warnings: List[Dict[str, str]]
    def to_dict(self) -> Dict[str, Any]: ...

ArrayLike = Union[npt.ArrayLike, Recording]
Window = Union[str, Tuple[str, float]]

def read(
    path: Union[str, PathLike[str]],
    fs: Optional[float] = None,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
    scale: Optional[Sequence[float]] = None,
    format: Optional[str] = None,
) -> Recording: ...
def psd(
    x: ArrayLike, fs: Optional[float] = None, nperseg: Optional[int] = None,
    noverlap: Optional[int] = None, nfft: Optional[int] = None, window: Window = "hann",
    detrend: Union[str, bool] = "constant", scaling: str = "density", average: str = "mean",
    *, names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> PsdResult: ...
def csd(
    x: ArrayLike, y: ArrayLike, fs: Optional[float] = None, nperseg: Optional[int] = None,
    noverlap: Optional[int] = None, nfft: Optional[int] = None, window: Window = "hann",
    detrend: Union[str, bool] = "constant", scaling: str = "density", average: str = "mean",
) -> CsdResult: ...
def coherence(
    x: ArrayLike, y: ArrayLike, fs: Optional[float] = None, nperseg: Optional[int] = None,
    noverlap: Optional[int] = None, nfft: Optional[int] = None, window: Window = "hann",
    detrend: Union[str, bool] = "constant", scaling: str = "density", average: str = "mean",
) -> CoherenceResult: ...
def spectrogram(
    x: ArrayLike, fs: Optional[float] = None, nperseg: Optional[int] = None,
    noverlap: Optional[int] = None, nfft: Optional[int] = None, window: Window = "hann",
    detrend: Union[str, bool] = "constant", scaling: str = "density",
    *, name: Optional[str] = None, unit: Optional[str] = None,
) -> SpectrogramResult: ...
def autocorr(
    x: ArrayLike, fs: Optional[float] = None, normalization: str = "biased",
    max_lag: Optional[float] = None, keep_mean: bool = False,
    *, names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> AutocorrResult: ...
def check(
    x: ArrayLike, fs: Optional[float] = None, max_freq: Optional[float] = None,
    sensor_range: Optional[float] = None, time_domain: bool = False,
    *, names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> CheckResult: ...
def alias(
    freq: Union[float, Sequence[float]], fs: float, bits: Optional[int] = None,
    full_scale: float = 1.0,
) -> AliasResult: ...
def damping(
    x: ArrayLike, fs: Optional[float] = None, band: Optional[Tuple[float, float]] = None,
    *, channel: Optional[Union[str, int]] = None, all_modes: bool = False,
    start: Optional[float] = None, end: Optional[float] = None, cycles: Optional[float] = None,
    mass: Optional[float] = None, stiffness: Optional[float] = None,
    inertia: Optional[float] = None, torsional_stiffness: Optional[float] = None,
    exp_window_tau: Optional[float] = None, band_order: int = 4,
    names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> DampingResult: ...
def oma(
    x: ArrayLike, fs: Optional[float] = None, method: str = "efdd",
    band: Optional[Tuple[float, float]] = None, fmax: Optional[float] = None,
    nperseg: Optional[int] = None, noverlap: Optional[int] = None, nfft: Optional[int] = None,
    window: Window = "hann", detrend: Union[str, bool] = "constant",
    *, block_rows: Optional[int] = None, orders: Optional[Tuple[int, int]] = None,
    references: Optional[Sequence[Union[str, int]]] = None,
    names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> OmaResult: ...
def frf(
    force: ArrayLike, responses: Optional[ArrayLike] = None, fs: Optional[float] = None,
    estimator: str = "h1", excitation: Optional[str] = None, window: Optional[str] = None,
    exponential: Optional[float] = None, force_window: Optional[float] = None,
    frame: Optional[float] = None, pretrigger: Optional[float] = None,
    trigger: Optional[float] = None, force_range: Optional[float] = None,
    response_range: Optional[float] = None, modes_hz: Optional[Sequence[float]] = None,
    nperseg: Optional[int] = None, noverlap: Optional[int] = None, nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant", form: Optional[str] = None,
    *, input: Optional[Union[str, int]] = None,
    output: Optional[Sequence[Union[str, int]]] = None,
    names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> FrfResult: ...
def modes(
    x: Any, responses: Optional[ArrayLike] = None, fs: Optional[float] = None,
    method: str = "peak", fmin: Optional[float] = None, fmax: Optional[float] = None,
    max_modes: Optional[int] = None,
    *, input: Optional[Union[str, int]] = None,
    output: Optional[Sequence[Union[str, int]]] = None, include_mains: bool = False,
    mains_hz: Optional[Sequence[float]] = None, min_prominence: Optional[float] = None,
    noise_factor: Optional[float] = None, min_coherence: Optional[float] = None,
    min_separation: Optional[float] = None, indicator: str = "svd", estimator: str = "h1",
    window: str = "none", orders: Optional[Tuple[int, int]] = None,
    band: Optional[Tuple[float, float]] = None, select: Optional[Sequence[float]] = None,
    poles: bool = False, freq_tol: Optional[float] = None, zeta_tol: Optional[float] = None,
    mac_tol: Optional[float] = None, compare: Union[str, PathLike[str], None] = None,
    names: Optional[Sequence[str]] = None, units: Optional[Sequence[str]] = None,
) -> ModesResult: ...
def report(
    paths: Union[str, PathLike[str], Recording, Sequence[Union[str, PathLike[str], Recording]]],
    out_dir: Union[str, PathLike[str], None] = None,
    *, force: bool = False, input: Optional[Union[str, int]] = None,
    output: Optional[Sequence[Union[str, int]]] = None, nperseg: Optional[int] = None,
    noverlap: Optional[int] = None, nfft: Optional[int] = None, window: Any = "hann",
    max_lag: Optional[float] = None, band: Optional[Tuple[float, float]] = None,
    fmin: Optional[float] = None, fmax: Optional[float] = None, max_modes: Optional[int] = None,
) -> ReportResult: ...
