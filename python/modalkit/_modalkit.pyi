# Stubs of the native half (modalkit._modalkit). The public API is modalkit/__init__.py,
# which checks the arrays and wraps these documents in typed results.
from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class ModalkitError(Exception):
    hint: Optional[str]

class InputError(ModalkitError): ...
class SettingError(InputError): ...
class AnalysisError(ModalkitError): ...
class OutputError(ModalkitError): ...

Doc = Dict[str, Any]
F64_2D = npt.NDArray[np.float64]

def read(
    path: Union[str, PathLike[str]],
    fs: Optional[float] = ...,
    names: Optional[List[str]] = ...,
    units: Optional[List[str]] = ...,
    scale: Optional[List[float]] = ...,
    format: Optional[str] = ...,
) -> Doc: ...
class PsdDocument:
    """The psd command's output, kept native; document() builds its JSON document."""
    def document(self) -> Doc: ...
    def summary(self, source: Optional[str] = ...) -> str: ...

def psd(
    x: F64_2D, fs: float, names: List[str], units: List[str],
    nperseg: Optional[int] = ..., noverlap: Optional[int] = ..., nfft: Optional[int] = ...,
    window: str = ..., detrend: str = ..., scaling: str = ..., average: str = ...,
    cross: bool = ...,
) -> Tuple[
    PsdDocument,
    npt.NDArray[np.float64],
    F64_2D,
    List[Tuple[str, str]],
    Optional[npt.NDArray[np.complex128]],
    Optional[npt.NDArray[np.float64]],
]: ...
def spectrogram(
    x: F64_2D, fs: float, names: List[str], units: List[str],
    nperseg: Optional[int] = ..., noverlap: Optional[int] = ..., nfft: Optional[int] = ...,
    window: str = ..., detrend: str = ..., scaling: str = ..., source: Optional[str] = ...,
) -> Doc: ...
def autocorr(
    x: F64_2D, fs: float, names: List[str], units: List[str],
    normalization: str = ..., max_lag: Optional[float] = ..., keep_mean: bool = ...,
    source: Optional[str] = ...,
) -> Doc: ...
def check(
    x: F64_2D, fs: float, names: List[str], units: List[str],
    max_freq: Optional[float] = ..., sensor_range: Optional[float] = ..., time_domain: bool = ...,
    source: Optional[str] = ...,
) -> Doc: ...
def alias(freq: List[float], fs: float, bits: Optional[int] = ..., full_scale: float = ...) -> Doc: ...
def damping(
    x: F64_2D, fs: float, names: List[str], units: List[str],
    channel: Optional[str] = ..., band: Optional[Tuple[float, float]] = ..., all_modes: bool = ...,
    start: Optional[float] = ..., end: Optional[float] = ..., cycles: Optional[float] = ...,
    mass: Optional[float] = ..., stiffness: Optional[float] = ..., inertia: Optional[float] = ...,
    torsional_stiffness: Optional[float] = ..., exp_window_tau: Optional[float] = ...,
    band_order: int = ...,
) -> Doc: ...
def oma(
    x: F64_2D, fs: float, names: List[str], units: List[str], method: str = ...,
    band: Optional[Tuple[float, float]] = ..., fmax: Optional[float] = ...,
    nperseg: Optional[int] = ..., noverlap: Optional[int] = ..., nfft: Optional[int] = ...,
    window: str = ..., detrend: str = ..., block_rows: Optional[int] = ...,
    orders: Optional[Tuple[int, int]] = ..., references: Optional[List[int]] = ...,
) -> Doc: ...
def frf(
    x: F64_2D, fs: float, names: List[str], units: List[str], input: str,
    outputs: Optional[List[str]] = ..., estimator: str = ..., excitation: Optional[str] = ...,
    window: Optional[str] = ..., exponential: Optional[float] = ...,
    force_window: Optional[float] = ..., frame: Optional[float] = ...,
    pretrigger: Optional[float] = ..., trigger: Optional[float] = ...,
    force_range: Optional[float] = ..., response_range: Optional[float] = ...,
    modes_hz: Optional[List[float]] = ..., nperseg: Optional[int] = ...,
    noverlap: Optional[int] = ..., nfft: Optional[int] = ..., detrend: str = ...,
    form: Optional[str] = ...,
) -> Tuple[Doc, FrfNative]: ...
class FrfNative:
    """An FRF result kept native, for modes(frf=...)."""

def modes(
    x: Optional[F64_2D] = ..., fs: Optional[float] = ..., names: Optional[List[str]] = ...,
    units: Optional[List[str]] = ..., frf: Optional[FrfNative] = ...,
    paths: Optional[List[str]] = ..., input: Optional[str] = ...,
    outputs: Optional[List[str]] = ..., method: str = ..., fmin: Optional[float] = ...,
    fmax: Optional[float] = ..., max_modes: Optional[int] = ..., include_mains: bool = ...,
    mains_hz: Optional[List[float]] = ..., min_prominence: Optional[float] = ...,
    noise_factor: Optional[float] = ..., min_coherence: Optional[float] = ...,
    min_separation: Optional[float] = ..., indicator: str = ..., estimator: str = ...,
    window: str = ..., orders: Optional[Tuple[int, int]] = ...,
    band: Optional[Tuple[float, float]] = ..., select: Optional[List[float]] = ...,
    poles: bool = ..., freq_tol: Optional[float] = ..., zeta_tol: Optional[float] = ...,
    mac_tol: Optional[float] = ..., compare: Optional[str] = ...,
) -> Doc: ...
def report(
    paths: List[str], out_dir: Optional[str] = ..., force: bool = ...,
    input: Optional[str] = ..., outputs: Optional[List[str]] = ...,
    nperseg: Optional[int] = ..., noverlap: Optional[int] = ..., nfft: Optional[int] = ...,
    window: str = ..., max_lag: Optional[float] = ..., band: Optional[Tuple[float, float]] = ...,
    fmin: Optional[float] = ..., fmax: Optional[float] = ..., max_modes: Optional[int] = ...,
) -> Doc: ...
