"""modalkit: experimental vibration and modal analysis, numpy in and out.

Every function calls modalkit's command layer (the same code as the ``modalkit``
command line) and returns a typed result whose attributes are the command's JSON
field names (``modalkit psd --json`` has ``frequency_hz``, so ``psd(...)`` has
``.frequency_hz``). Arrays are numpy arrays; ``.to_dict()`` gives the document.
Warnings are raised as :class:`ModalkitWarning` (with the CLI's ``.code``); errors
are :class:`ModalkitError` and its relatives, with the CLI's hint in ``.hint``.

Functions that take samples accept a 1-D array (one channel), a 2-D array of
shape (channels, samples), or a :class:`Recording` from :func:`read` (then
``fs`` and the channel names come from the file). The long work runs with the
GIL released, so threads (and Dask workers with threads) run in parallel.
"""

from __future__ import annotations

import warnings as _warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _modalkit
from ._modalkit import AnalysisError, InputError, ModalkitError, OutputError, SettingError

__version__: str = _modalkit.__version__

__all__ = [
    "read",
    "psd",
    "csd",
    "coherence",
    "spectrogram",
    "autocorr",
    "check",
    "alias",
    "damping",
    "oma",
    "frf",
    "modes",
    "report",
    "Recording",
    "Result",
    "PsdResult",
    "CsdResult",
    "CoherenceResult",
    "SpectrogramResult",
    "AutocorrResult",
    "CheckResult",
    "AliasResult",
    "DampingResult",
    "OmaResult",
    "FrfResult",
    "ModesResult",
    "ReportResult",
    "ModalkitError",
    "InputError",
    "SettingError",
    "AnalysisError",
    "OutputError",
    "ModalkitWarning",
]


class ModalkitWarning(UserWarning):
    """A warning of a modalkit command, with its stable ``code`` (as in the JSON)."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message


class Result:
    """A command's result: one attribute per field of the command's JSON document.

    Every result has ``settings`` (every setting used, defaults resolved),
    ``warnings`` (a list of ``{"code", "message"}``), ``schema_version``,
    ``command`` and ``modalkit_version``; the other attributes are the
    command's own fields.
    """

    def __init__(self, doc: Dict[str, Any], native: Any = None, source: Optional[str] = None) -> None:
        self.__dict__.update(doc)
        if native is not None:
            # The rest of the document is built on first use (see _load), the text summary
            # too (see summary).
            self.__dict__["_native"] = native
            self.__dict__["_summary_native"] = (native, source)

    def summary(self) -> str:
        """The plain-text summary the command line prints for this result (``modalkit psd``,
        ``modalkit frf``, ...), byte for byte, with settings named as this package's keyword
        arguments (`` `max_freq` ``). Results from arrays name the file ``(array)``; from a
        :class:`Recording`, its path."""
        text = self.__dict__.get("_summary")
        if text is None:
            native, source = self.__dict__.get("_summary_native", (None, None))
            if native is None:
                raise AttributeError(f"{type(self).__name__!r} has no text summary")
            text = native.summary(source)
            self.__dict__["_summary"] = text
        return text

    def _load(self) -> None:
        """Fills in the fields not given at construction from the native document (built once,
        on first use: for short records it costs more than the analysis). Fields already set
        are kept."""
        native = self.__dict__.get("_native")
        if native is None:
            return
        for k, v in native.document().items():
            self.__dict__.setdefault(k, v)
        self.__dict__.pop("_native", None)

    def __getattr__(self, name: str) -> Any:
        # Only called when an attribute is missing: the first look at a document field.
        if name.startswith("__") or "_native" not in self.__dict__:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        self._load()
        try:
            return self.__dict__[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__!r} object has no attribute {name!r}"
            ) from None

    def __dir__(self) -> List[str]:
        self._load()
        return list(super().__dir__())

    def __getstate__(self) -> Dict[str, Any]:
        # Pickled (e.g. sent between Dask workers) as the complete document; native handles
        # (such as an FRF result's, for `modes`) stay in the process.
        self._load()
        state = {k: v for k, v in self.__dict__.items() if not k.startswith("_")}
        if "_summary" in self.__dict__ or "_summary_native" in self.__dict__:
            state["_summary"] = self.summary()
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)

    def to_dict(self) -> Dict[str, Any]:
        """The document as a dict (numeric arrays as numpy arrays)."""
        self._load()
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_")}

    def __repr__(self) -> str:
        self._load()
        fields = ", ".join(
            sorted(
                k for k in self.__dict__ if k not in ("settings", "warnings") and not k.startswith("_")
            )
        )
        return f"{type(self).__name__}({fields})"


class PsdResult(Result):
    """``psd``: ``frequency_hz`` (Hz), ``psd`` (1-D for one channel, one row per
    channel otherwise), ``channels`` (per channel: ``name``, ``unit``, ``psd``,
    ``peak_frequency_hz``, ``peak_value``, ``rms``), ``unit``, ``df_hz``,
    ``enbw_hz``, ``averages``, ``samples``, ``duration_s``, ``sample_rate_hz``."""


class CsdResult(Result):
    """``csd``: ``frequency_hz``, ``csd`` (complex, conj(X) Y as scipy),
    ``coherence``, plus the ``psd`` command's fields (``channels``, ``cross``, ...)."""


class CoherenceResult(Result):
    """``coherence``: ``frequency_hz``, ``coherence`` (magnitude-squared, 0..1),
    plus the ``psd`` command's fields."""


class SpectrogramResult(Result):
    """``spectrogram``: ``time_s`` (segment centres), ``frequency_hz``, ``power``
    (one row per time, one column per frequency), ``unit``, ``samples``."""


class AutocorrResult(Result):
    """``autocorr``: ``lag_s``, ``autocorrelation`` (one channel) and ``channels``."""


class CheckResult(Result):
    """``check``: ``status`` (ok / warning / error), ``findings`` (code, severity,
    message, hint, channel), ``measures``, ``channels``, ``nyquist_hz``."""


class AliasResult(Result):
    """``alias``: ``tones`` (apparent frequency of each tone) and ``quantization``."""


class DampingResult(Result):
    """``damping``: ``zeta``, ``zeta_ci95``, ``natural_frequency_hz``,
    ``damped_frequency_hz``, ``log_decrement``, ``envelope``, ``half_power``,
    ``amplitude_dependence``, ``peaks_used``, ``modes`` (with ``all_modes``), ..."""


class OmaResult(Result):
    """``oma``: ``method``, ``modes`` (each with ``frequency_hz``, ``zeta`` (None for
    fdd), ``shape`` (per output: ``output``, ``re``, ``im``), ``mpc``, ``harmonic``, ...),
    ``candidates`` (peaks or clusters not taken as modes, with the reason), ``outputs``
    (channel names), ``sample_rate_hz``, ``samples``, ``duration_s``."""


class FrfResult(Result):
    """``frf``: ``frequency_hz``, ``frf`` (per output: ``output``, ``unit``, ``form``,
    ``h1`` and ``h2`` as ``re``/``im``, ``coherence``, ``random_error``), ``hits`` (the
    hit log: ``start_s``, ``peak_force``, ``accepted``, ``reason``, ...),
    ``hits_accepted``, ``averages``, ``estimator``, ``excitation``, ``df_hz``,
    ``input_channel``, ``exponential_window``, ``coherence_informative``.

    Also, not in the JSON document: ``h1`` and ``h2`` (complex, one row per output) and
    ``coherence`` (one row per output)."""


class ModesResult(Result):
    """``modes``: ``modes`` (peak picking: per mode ``frequency_hz``, ``zeta`` (the headline
    damping), ``zeta_method``, ``zeta_half_power``, ``zeta_fit``, ``half_power``, ``shape``
    (per output: ``output``, ``value``), ``magnitude``, ``coherence``, ``warnings``, ...;
    LSCF: ``frequency_hz``, ``zeta``, spreads, ``shape`` with ``complex``, ``mpc``, ``mpd``),
    ``candidates`` (peaks or pole clusters not taken as modes, with the reason), ``mac``,
    ``outputs``, ``averages``; peak picking also ``mains``, ``rejected``, ``df_hz``,
    ``estimator``, ``comparison``; LSCF ``fit_error`` and ``stabilization``."""


class ReportResult(Result):
    """``report``: the fields of ``report.json``: ``input`` (each file with its sha256),
    ``settings``, ``warnings``, ``notes``, ``plan`` (what the report ran on which data and
    why), ``recordings`` (per file: ``channels``, ``check``, ``psd``, ``spectrogram``,
    ``autocorr``, ``damping``, ``oma``, each a section with ``section_status``), ``frf``,
    ``modes``, ``lscf``. ``out_dir`` is the folder written (None when none was)."""


class Recording:
    """A recording read by :func:`read`.

    Attributes
    ----------
    fs : float
        Sample rate, Hz.
    channels : list of str
        Channel names.
    units : list of str
        Channel units ('' when the file states none).
    data : numpy.ndarray
        float64, shape (channels, samples).
    metadata : list of (str, str)
        The file's ``key: value`` metadata.
    format : str
        ``csv``, ``wav``, ``uff``, ...
    path : str
        The file.
    warnings : list of dict
        The reader's warnings (also raised as :class:`ModalkitWarning`).
    """

    def __init__(self, doc: Dict[str, Any]) -> None:
        self.__dict__.update(doc)

    def to_dict(self) -> Dict[str, Any]:
        """The recording as a dict."""
        return dict(self.__dict__)

    def __repr__(self) -> str:
        return (
            f"Recording({self.path!r}, fs={self.fs}, channels={self.channels}, "
            f"samples={self.data.shape[1]})"
        )


ArrayLike = Union[np.ndarray, Sequence[float], Sequence[Sequence[float]], Recording]


def _error(cls: type, message: str, hint: Optional[str] = None) -> Exception:
    e = cls(message)
    e.hint = hint
    return e


def _source(x: Any) -> Optional[str]:
    """The file a text summary names: a Recording's path (None for arrays)."""
    return x.path if isinstance(x, Recording) else None


def _warn(doc: Dict[str, Any]) -> None:
    for w in doc.get("warnings") or ():
        _warnings.warn(ModalkitWarning(w["code"], w["message"]), stacklevel=3)


def _warn_pairs(pairs: Sequence[Tuple[str, str]]) -> None:
    for code, message in pairs:
        _warnings.warn(ModalkitWarning(code, message), stacklevel=3)


def _force_responses(
    force: ArrayLike,
    responses: ArrayLike,
    fs: Optional[float],
    names: Optional[Sequence[str]],
    units: Optional[Sequence[str]],
) -> Tuple[np.ndarray, float, List[str], List[str]]:
    """The rows [force, *responses] of :func:`frf` and :func:`modes` given as arrays, with
    their fs, names and units (defaults: ``force``, ``response1``, ...; no units)."""
    f, fs, _, _, _ = _samples(force, fs, None, None, "force")
    r, _, _, _, _ = _samples(responses, fs, None, None, "responses")
    if f.shape[0] != 1:
        raise _error(InputError, "`force` must be one channel (1-D)")
    if f.shape[1] != r.shape[1]:
        raise _error(
            InputError,
            f"`force` has {f.shape[1]} samples and `responses` {r.shape[1]}: they must be of one length",
        )
    a = np.concatenate([f, r])
    n = r.shape[0]
    if names is None:
        names = ["force"] + (["response"] if n == 1 else [f"response{i + 1}" for i in range(n)])
    if units is None:
        units = [""] * (n + 1)
    names, units = list(names), list(units)
    if len(names) != n + 1 or len(units) != n + 1:
        raise _error(
            InputError,
            f"`names` and `units` name [force, *responses]: {n + 1} each, got "
            f"{len(names)} and {len(units)}",
        )
    return a, fs, names, units


def _samples(
    x: ArrayLike,
    fs: Optional[float],
    names: Optional[Sequence[str]],
    units: Optional[Sequence[str]],
    what: str = "x",
) -> Tuple[np.ndarray, float, List[str], List[str], bool]:
    """(channels, samples) float64 C-contiguous data (no copy when it already is), fs,
    names, units, and whether the input was 1-D."""
    if isinstance(x, Recording):
        a = x.data
        fs = x.fs if fs is None else fs
        names = x.channels if names is None else names
        units = x.units if units is None else units
    else:
        a = np.asarray(x)
    if a.dtype.kind not in "fiu":
        raise _error(
            InputError,
            f"`{what}` must be an array of real numbers, got dtype {a.dtype}",
            "pass float samples, e.g. np.asarray(x, dtype=float)",
        )
    if a.ndim == 0 or a.ndim > 2:
        raise _error(
            InputError,
            f"`{what}` must be 1-D (one channel) or 2-D (channels, samples), got {a.ndim}-D",
            "a single channel is a 1-D array of samples",
        )
    one = a.ndim == 1
    a = np.ascontiguousarray(a.reshape(1, -1) if one else a, dtype=np.float64)
    if fs is None:
        raise _error(SettingError, "`fs` is missing", "give the sample rate in Hz")
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise _error(SettingError, f"`fs` must be a number of Hz, got {fs!r}") from None
    n = a.shape[0]
    if names is None:
        names = [what] if n == 1 else [f"{what}{i + 1}" for i in range(n)]
    if units is None:
        units = [""] * n
    return a, fs, list(names), list(units), one


def _detrend(detrend: Union[str, bool]) -> str:
    if detrend is False:
        return "none"
    if not isinstance(detrend, str):
        raise _error(SettingError, "`detrend` must be 'constant', 'linear' or False")
    return detrend


def _window(window: Any) -> str:
    if isinstance(window, tuple) and len(window) == 2 and window[0] == "tukey":
        return f"tukey:{window[1]}"
    if not isinstance(window, str):
        raise _error(
            SettingError,
            f"`window` must be a name (hann, hamming, blackman, blackmanharris, flattop, "
            f"boxcar, tukey) or ('tukey', alpha), got {window!r}",
        )
    return window


def _int_or_none(name: str, v: Any) -> Optional[int]:
    if v is None:
        return None
    if isinstance(v, (bool, float)) or not isinstance(v, (int, np.integer)) or v < 0:
        raise _error(SettingError, f"`{name}` must be a non-negative integer, got {v!r}")
    return int(v)


def read(
    path: Any,
    fs: Optional[float] = None,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
    scale: Optional[Sequence[float]] = None,
    format: Optional[str] = None,
) -> Recording:
    """Read a recording (CSV, WAV, UFF).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    fs : float, optional
        Sample rate in Hz, for files without a time column (or to override it).
    names, units : sequence of str, optional
        Channel names and units, where the file has none.
    scale : sequence of float, optional
        Per-channel factors applied to the samples (e.g. sensitivities).
    format : {'csv', 'wav', 'uff'}, optional
        The format; by default from the extension, else the first bytes.

    Returns
    -------
    Recording
        ``.fs``, ``.channels``, ``.units`` and ``.data`` (float64, channels x samples).

    Raises
    ------
    InputError
        The file cannot be read as a recording (the message names the line and column).

    Examples
    --------
    >>> rec = modalkit.read("data/decay_sdof.csv")   # doctest: +SKIP
    >>> rec.data.shape                               # doctest: +SKIP
    (1, 5000)
    """
    doc = _modalkit.read(path, fs, names and list(names), units and list(units),
                         scale and list(scale), format)
    _warn(doc)
    return Recording(doc)


def psd(
    x: ArrayLike,
    fs: Optional[float] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    window: Any = "hann",
    detrend: Union[str, bool] = "constant",
    scaling: str = "density",
    average: str = "mean",
    *,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
) -> PsdResult:
    """Power spectral density by Welch's method (as ``scipy.signal.welch``).

    Parameters
    ----------
    x : array_like or Recording
        Samples: 1-D, or 2-D of shape (channels, samples).
    fs : float
        Sample rate, Hz (taken from a Recording when omitted).
    nperseg : int, optional
        Segment length. Default: the largest power of two giving at least 16
        half-overlapping averages, between 256 and 65536 (never longer than the
        record). Note: scipy's default is 256.
    noverlap : int, optional
        Overlap in samples; default ``nperseg // 2``.
    nfft : int, optional
        FFT length (>= nperseg, zero-padded); default ``nperseg``.
    window : str or ('tukey', alpha), optional
        hann (periodic), hamming, blackman, blackmanharris, flattop, boxcar, tukey.
    detrend : {'constant', 'linear', False}, optional
        Per-segment detrend.
    scaling : {'density', 'spectrum'}, optional
        unit^2/Hz or unit^2.
    average : {'mean', 'median'}, optional
        How segments are averaged (median with scipy's bias correction).
    names, units : sequence of str, optional
        Channel names and units (for the result's ``channels`` and ``unit``).

    Returns
    -------
    PsdResult
        ``frequency_hz`` and ``psd`` (1-D for one channel, one row per channel
        otherwise), ``settings``, ``warnings`` and the ``psd`` command's fields.

    Raises
    ------
    InputError
        Not real numbers, 0-d, NaN/inf samples, fewer samples than one segment.
    SettingError
        ``fs <= 0``, ``noverlap >= nperseg``, ``nfft < nperseg``, unknown window.

    Examples
    --------
    >>> import numpy as np, modalkit
    >>> x = np.sin(2 * np.pi * 50 * np.arange(4096) / 1000.0)
    >>> r = modalkit.psd(x, 1000.0, nperseg=1024)
    >>> float(r.frequency_hz[np.argmax(r.psd)])
    50.78125
    """
    a, fs, names, units, _ = _samples(x, fs, names, units)
    native, freq, auto, warns, _, _ = _modalkit.psd(
        a, fs, names, units,
        _int_or_none("nperseg", nperseg), _int_or_none("noverlap", noverlap),
        _int_or_none("nfft", nfft), _window(window), _detrend(detrend), scaling, average,
        False,
    )
    _warn_pairs(warns)
    # One channel gives a 1-D psd, as the document's `psd` field (a one-channel Recording too).
    doc = {"frequency_hz": freq, "psd": auto[0] if auto.shape[0] == 1 else auto}
    return PsdResult(doc, native, _source(x))


def _pair(x: ArrayLike, y: ArrayLike, fs: Optional[float], kw: Dict[str, Any]) -> Tuple[Any, Dict[str, Any]]:
    xa, fs, _, ux, _ = _samples(x, fs, None, None, "x")
    ya, _, _, uy, _ = _samples(y, fs, None, None, "y")
    if xa.shape[0] != 1 or ya.shape[0] != 1:
        raise _error(InputError, "`x` and `y` must each be one channel (1-D)")
    if xa.shape[1] != ya.shape[1]:
        raise _error(
            InputError,
            f"`x` has {xa.shape[1]} samples and `y` {ya.shape[1]}: they must be of one length",
        )
    both = np.concatenate([xa, ya])
    native, freq, _, warns, pxy, cxy = _modalkit.psd(
        both, fs, ["x", "y"], [ux[0], uy[0]],
        _int_or_none("nperseg", kw["nperseg"]), _int_or_none("noverlap", kw["noverlap"]),
        _int_or_none("nfft", kw["nfft"]), _window(kw["window"]), _detrend(kw["detrend"]),
        kw["scaling"], kw["average"], True,
    )
    _warn_pairs(warns)
    return native, {"frequency_hz": freq, "csd": pxy, "coherence": cxy}


def csd(
    x: ArrayLike,
    y: ArrayLike,
    fs: Optional[float] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    window: Any = "hann",
    detrend: Union[str, bool] = "constant",
    scaling: str = "density",
    average: str = "mean",
) -> CsdResult:
    """Cross spectral density by Welch's method (as ``scipy.signal.csd``: conj(X) Y).

    Parameters
    ----------
    x, y : array_like
        Two channels of one length (1-D).
    fs, nperseg, noverlap, nfft, window, detrend, scaling, average
        As :func:`psd`.

    Returns
    -------
    CsdResult
        ``frequency_hz``, ``csd`` (complex), ``coherence`` and the ``psd --cross``
        fields (``channels``, ``cross``).

    Raises
    ------
    InputError, SettingError
        As :func:`psd`; also when ``x`` and ``y`` differ in length.
    """
    native, doc = _pair(x, y, fs, locals())
    return CsdResult(doc, native)


def coherence(
    x: ArrayLike,
    y: ArrayLike,
    fs: Optional[float] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    window: Any = "hann",
    detrend: Union[str, bool] = "constant",
    scaling: str = "density",
    average: str = "mean",
) -> CoherenceResult:
    """Magnitude-squared coherence |Pxy|^2 / (Pxx Pyy) (as ``scipy.signal.coherence``).

    Parameters
    ----------
    x, y : array_like
        Two channels of one length (1-D).
    fs, nperseg, noverlap, nfft, window, detrend, scaling, average
        As :func:`psd`.

    Returns
    -------
    CoherenceResult
        ``frequency_hz`` and ``coherence`` (0..1), with the ``psd --cross`` fields.
    """
    native, doc = _pair(x, y, fs, locals())
    return CoherenceResult(doc, native)


def spectrogram(
    x: ArrayLike,
    fs: Optional[float] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    window: Any = "hann",
    detrend: Union[str, bool] = "constant",
    scaling: str = "density",
    *,
    name: Optional[str] = None,
    unit: Optional[str] = None,
) -> SpectrogramResult:
    """Spectrogram of one channel (as ``scipy.signal.spectrogram``, mode 'psd').

    Parameters
    ----------
    x : array_like
        One channel (1-D, or a one-channel Recording).
    fs, nperseg, noverlap, nfft, window, detrend, scaling
        As :func:`psd` (window hann, noverlap nperseg // 2: the ``spectrogram``
        command's defaults; scipy's spectrogram defaults to ('tukey', 0.25) and
        nperseg // 8). The default nperseg aims at about 100 slices (64..8192).
    name, unit : str, optional
        The channel's name and unit.

    Returns
    -------
    SpectrogramResult
        ``time_s`` (segment centres, s), ``frequency_hz`` and ``power`` (shape
        (times, frequencies): ``power.T`` is scipy's ``Sxx``).
    """
    a, fs, names, units, _ = _samples(
        x, fs, None if name is None else [name], None if unit is None else [unit]
    )
    doc = _modalkit.spectrogram(
        a, fs, names, units,
        _int_or_none("nperseg", nperseg), _int_or_none("noverlap", noverlap),
        _int_or_none("nfft", nfft), _window(window), _detrend(detrend), scaling, _source(x),
    )
    _warn(doc)
    return SpectrogramResult(doc)


def autocorr(
    x: ArrayLike,
    fs: Optional[float] = None,
    normalization: str = "biased",
    max_lag: Optional[float] = None,
    keep_mean: bool = False,
    *,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
) -> AutocorrResult:
    """Autocorrelation by zero-padded FFT, mean removed first.

    Parameters
    ----------
    x : array_like or Recording
        1-D or (channels, samples).
    fs : float
        Sample rate, Hz.
    normalization : {'biased', 'unbiased', 'coeff'}, optional
        1/N, 1/(N-|k|), or R[0] = 1.
    max_lag : float, optional
        Largest lag in seconds; default 10 % of the record.
    keep_mean : bool, optional
        Do not remove the mean.

    Returns
    -------
    AutocorrResult
        ``lag_s``, ``autocorrelation`` (one channel) and ``channels``.
    """
    a, fs, names, units, _ = _samples(x, fs, names, units)
    doc = _modalkit.autocorr(a, fs, names, units, normalization, max_lag, bool(keep_mean), _source(x))
    _warn(doc)
    return AutocorrResult(doc)


def check(
    x: ArrayLike,
    fs: Optional[float] = None,
    max_freq: Optional[float] = None,
    sensor_range: Optional[float] = None,
    time_domain: bool = False,
    *,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
) -> CheckResult:
    """Sampling, aliasing and signal-quality checks (as ``modalkit check``).

    Parameters
    ----------
    x : array_like or Recording
        1-D or (channels, samples).
    fs : float
        Sample rate, Hz.
    max_freq : float, optional
        Highest frequency of interest, Hz: checks fs against it.
    sensor_range : float, optional
        +-range of the sensor in the channels' unit (clipping near it).
    time_domain : bool, optional
        The record is for time-domain work (fewer than 10 samples per cycle warns).

    Returns
    -------
    CheckResult
        ``status``, ``findings`` (each with ``code``, ``severity``, ``message``,
        ``hint``), ``measures``. Warning and error findings are also raised as
        :class:`ModalkitWarning`.
    """
    a, fs, names, units, _ = _samples(x, fs, names, units)
    doc = _modalkit.check(
        a, fs, names, units, max_freq, sensor_range, bool(time_domain), _source(x)
    )
    _warn(doc)
    return CheckResult(doc)


def alias(
    freq: Union[float, Sequence[float]],
    fs: float,
    bits: Optional[int] = None,
    full_scale: float = 1.0,
) -> AliasResult:
    """Where tones appear after sampling at ``fs`` (aliasing), with an explanation.

    Parameters
    ----------
    freq : float or sequence of float
        Tone frequencies, Hz.
    fs : float
        Sample rate, S/s.
    bits : int, optional
        Converter word length: adds the quantization figures.
    full_scale : float, optional
        Converter range +-full_scale (with ``bits``).

    Returns
    -------
    AliasResult
        ``tones`` (one per tone: apparent frequency, folding zone, explanation) and
        ``quantization``.
    """
    freqs = [float(freq)] if np.isscalar(freq) else [float(f) for f in freq]
    doc = _modalkit.alias(freqs, float(fs), bits, float(full_scale))
    _warn(doc)
    return AliasResult(doc)


def damping(
    x: ArrayLike,
    fs: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    *,
    channel: Optional[Union[str, int]] = None,
    all_modes: bool = False,
    start: Optional[float] = None,
    end: Optional[float] = None,
    cycles: Optional[float] = None,
    mass: Optional[float] = None,
    stiffness: Optional[float] = None,
    inertia: Optional[float] = None,
    torsional_stiffness: Optional[float] = None,
    exp_window_tau: Optional[float] = None,
    band_order: int = 4,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
) -> DampingResult:
    """Damping from a free decay (log decrement with a 95 % interval, Hilbert
    envelope, amplitude dependence, half-power), as ``modalkit damping``.

    Parameters
    ----------
    x : array_like or Recording
        The decay (1-D), or channels with ``channel`` choosing one.
    fs : float
        Sample rate, Hz.
    band : (float, float), optional
        Band-pass (low, high) Hz around one mode first (zero-phase Butterworth).
    channel : str or int, optional
        Name or 1-based number; default the first.
    all_modes : bool, optional
        Analyse every mode the spectrum shows (``modes``).
    start, end : float, optional
        Fit window, s.
    cycles : float, optional
        Fit at most this many cycles.
    mass, stiffness : float, optional
        For c = 2 zeta sqrt(k m) (``damping_coefficient``).
    inertia, torsional_stiffness : float, optional
        Torsional form of the same.
    exp_window_tau : float, optional
        Time constant of an exponential window on the record: its damping is removed.
    band_order : int, optional
        Butterworth order.

    Returns
    -------
    DampingResult
        ``zeta``, ``zeta_ci95``, ``natural_frequency_hz``, ``log_decrement``, ...

    Raises
    ------
    AnalysisError
        No usable decay (not oscillating, too few peaks, not decaying).
    """
    a, fs, names, units, _ = _samples(x, fs, names, units)
    doc = _modalkit.damping(
        a, fs, names, units, None if channel is None else str(channel),
        None if band is None else (float(band[0]), float(band[1])), bool(all_modes),
        start, end, cycles, mass, stiffness, inertia, torsional_stiffness,
        exp_window_tau, int(band_order),
    )
    _warn(doc)
    return DampingResult(doc)


def oma(
    x: ArrayLike,
    fs: Optional[float] = None,
    method: str = "efdd",
    band: Optional[Tuple[float, float]] = None,
    fmax: Optional[float] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    window: Any = "hann",
    detrend: Union[str, bool] = "constant",
    *,
    block_rows: Optional[int] = None,
    orders: Optional[Tuple[int, int]] = None,
    references: Optional[Sequence[Union[str, int]]] = None,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
) -> OmaResult:
    """Operational (output-only) modal analysis, as ``modalkit oma``.

    Parameters
    ----------
    x : array_like or Recording
        The response channels, (channels, samples); at least two for mode shapes.
    fs : float
        Sample rate, Hz (taken from a Recording when omitted).
    method : {'efdd', 'fdd', 'ssi'}, optional
        fdd: peaks of the first singular value of the spectral matrix (no damping);
        efdd: FDD plus damping from each peak's SDOF bell; ssi: covariance-driven
        stochastic subspace identification with stabilization and clustering.
    band : (float, float), optional
        Band searched for modes (low, high), Hz.
    fmax : float, optional
        Highest frequency of interest, Hz (the band's top when no band is given).
    nperseg, noverlap, nfft, window, detrend
        Welch settings of the spectral matrix, as :func:`psd`.
    block_rows : int, optional
        SSI: block rows of the correlation Hankel matrix (default 40).
    orders : (int, int), optional
        SSI: model orders (low, high) (default (2, 80), even orders).
    references : sequence of str or int, optional
        SSI: reference channels, by name or 1-based number (default all).
    names, units : sequence of str, optional
        Channel names and units.

    Returns
    -------
    OmaResult
        ``modes``, ``candidates``, ``outputs``, ``settings`` (spectral, EFDD or SSI
        settings as used), ``warnings``.

    Raises
    ------
    InputError
        Not real numbers, NaN/inf samples, too short a record.
    SettingError
        Unknown method, a band outside 0..Nyquist, too few block rows, bad orders.

    Examples
    --------
    >>> rec = modalkit.read("tests/data/synth/ambient_5dof_500hz.wav")  # doctest: +SKIP
    >>> r = modalkit.oma(rec, method="ssi")                             # doctest: +SKIP
    >>> [round(m["frequency_hz"], 1) for m in r.modes]                  # doctest: +SKIP
    [25.0, 73.0, 115.0, 147.8, 168.6]
    """
    a, fs, names, units, _ = _samples(x, fs, names, units)
    refs = None
    if references is not None:
        refs = []
        for ref in references:
            if isinstance(ref, str) and ref in names:
                refs.append(names.index(ref))
            elif isinstance(ref, (int, np.integer)) and not isinstance(ref, bool) and 1 <= ref <= len(names):
                refs.append(int(ref) - 1)
            else:
                raise _error(
                    SettingError,
                    f"`references`: {ref!r} is not one of the channels {names} "
                    f"(names or 1-based numbers)",
                )
    doc = _modalkit.oma(
        a, fs, names, units, str(method),
        None if band is None else (float(band[0]), float(band[1])),
        None if fmax is None else float(fmax),
        _int_or_none("nperseg", nperseg), _int_or_none("noverlap", noverlap),
        _int_or_none("nfft", nfft), _window(window), _detrend(detrend),
        _int_or_none("block_rows", block_rows),
        None if orders is None else (_int_or_none("orders", orders[0]), _int_or_none("orders", orders[1])),
        refs,
    )
    _warn(doc)
    return OmaResult(doc)


def _selector(c: Union[str, int], what: str) -> str:
    if isinstance(c, bool) or not isinstance(c, (str, int, np.integer)):
        raise _error(SettingError, f"`{what}` takes channel names or 1-based numbers, got {c!r}")
    return str(c)


def frf(
    force: ArrayLike,
    responses: Optional[ArrayLike] = None,
    fs: Optional[float] = None,
    estimator: str = "h1",
    excitation: Optional[str] = None,
    window: Optional[str] = None,
    exponential: Optional[float] = None,
    force_window: Optional[float] = None,
    frame: Optional[float] = None,
    pretrigger: Optional[float] = None,
    trigger: Optional[float] = None,
    force_range: Optional[float] = None,
    response_range: Optional[float] = None,
    modes_hz: Optional[Sequence[float]] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant",
    form: Optional[str] = None,
    *,
    input: Optional[Union[str, int]] = None,
    output: Optional[Sequence[Union[str, int]]] = None,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
    precision: str = "auto",
) -> FrfResult:
    """Frequency response functions H1 and H2 with coherence, as ``modalkit frf``.

    Hammer (impact) tests: hits are found on the force channel (trigger, double hits,
    overloads, responses that have not decayed are logged and rejected or warned about),
    one frame per hit, averaged over the accepted hits. Shaker (random) records: Welch
    segments (``nperseg`` given, or ``excitation='random'``).

    Parameters
    ----------
    force : array_like or Recording
        The force (input) channel, 1-D; or a Recording holding every channel (then give
        ``input`` and optionally ``output``, and leave ``responses`` out).
    responses : array_like, optional
        The response channels: 1-D (one) or 2-D (responses, samples), as long as ``force``.
    fs : float
        Sample rate, Hz (taken from a Recording when omitted).
    estimator : {'h1', 'h2'}, optional
        The primary estimator (both are always computed).
    excitation : {'impact', 'random'}, optional
        Default: random when ``nperseg`` is given, impact otherwise.
    window : str, optional
        Impact: 'none' (default), 'force-exponential' or 'hann' (warned about); random:
        any :func:`psd` window (default hann).
    exponential : float, optional
        Exponential window's value at the end of the frame (0..1), with
        ``window='force-exponential'``.
    force_window : float, optional
        Force window length after the pulse start, s.
    frame : float, optional
        Frame length per hit, s (default: three decay times, up to the hit spacing).
    pretrigger : float, optional
        Time kept before each pulse, s (default 1 % of the frame).
    trigger : float, optional
        Trigger level in noise standard deviations above the force baseline (default 10).
    force_range, response_range : float, optional
        Declared sensor ranges (+-value in the channel's unit): hits reaching them are
        overloads.
    modes_hz : sequence of float, optional
        Natural frequencies of interest: a warning when they lie above the hits' band.
    nperseg, noverlap, nfft, detrend
        Random excitation: Welch settings as :func:`psd`.
    form : {'receptance', 'mobility', 'accelerance'}, optional
        Convert the FRFs to this form (from each response's unit).
    input : str or int, optional
        With a Recording: the force channel (name or 1-based number).
    output : sequence of str or int, optional
        With a Recording: the response channels (default every channel but the input).
    names, units : sequence of str, optional
        Names and units of [force, *responses] (units decide the FRF form, e.g. 'N',
        'm/s^2').
    precision : {'auto', 'f32', 'f64'}, optional
        Precision of the FFTs. numpy arrays carry no bit depth, so 'auto' means f64 here;
        ``modalkit frf`` on a float32 or 8/16/24-bit WAV file chooses f32, so pass 'f32' to
        match it on such a record (H1 agrees with f64 to about 1e-5 relative).

    Returns
    -------
    FrfResult
        ``frequency_hz``, ``frf`` (per output), ``hits``, ``averages``, ``settings``,
        ``warnings``; ``h1``, ``h2`` (complex) and ``coherence`` as 2-D arrays.

    Raises
    ------
    AnalysisError
        No hit found on the force channel, or no usable hit (the message has the hit log).
    InputError, SettingError
        Shapes, NaN, unknown channels, settings that do not go together.

    Examples
    --------
    >>> rec = modalkit.read("data/hammer_3dof.csv")          # doctest: +SKIP
    >>> r = modalkit.frf(rec, input="force")                 # doctest: +SKIP
    >>> r.hits_accepted, r.h1.shape                          # doctest: +SKIP
    (4, (3, 1365))
    """
    if isinstance(force, Recording):
        if responses is not None:
            raise _error(
                InputError,
                "give either a Recording (with `input`, `output`) or `force` and `responses` arrays",
            )
        if input is None:
            raise _error(SettingError, "`input` is missing", "name the force channel, e.g. input='force'")
        a, fs, names, units, _ = _samples(force, fs, names, units)
        inp = _selector(input, "input")
        outs = None if output is None else [_selector(c, "output") for c in (
            [output] if isinstance(output, (str, int)) else output)]
    else:
        if responses is None:
            raise _error(InputError, "`responses` is missing", "frf(force, responses, fs)")
        a, fs, names, units = _force_responses(force, responses, fs, names, units)
        inp, outs = "1", None
    doc, native = _modalkit.frf(
        a, fs, names, units, inp, outs, str(estimator),
        None if excitation is None else str(excitation),
        None if window is None else str(window),
        exponential, force_window, frame, pretrigger, trigger, force_range, response_range,
        None if modes_hz is None else [float(m) for m in modes_hz],
        _int_or_none("nperseg", nperseg), _int_or_none("noverlap", noverlap),
        _int_or_none("nfft", nfft), _detrend(detrend),
        None if form is None else str(form), str(precision),
    )
    _warn(doc)
    rows = doc.get("frf") or []
    if rows:
        doc["h1"] = np.stack([o["h1"]["re"] + 1j * o["h1"]["im"] for o in rows])
        doc["h2"] = np.stack([o["h2"]["re"] + 1j * o["h2"]["im"] for o in rows])
        doc["coherence"] = np.stack([o["coherence"] for o in rows])
    doc["_frf"] = native
    return FrfResult(doc)


def _paths(p: Any) -> Optional[List[str]]:
    """A path, a Recording read from a file, or a sequence of them, as a list of str; None
    when ``p`` is none of these."""
    import os

    if isinstance(p, (str, os.PathLike)):
        return [os.fspath(p)]
    if isinstance(p, Recording):
        return [p.path]
    if isinstance(p, (list, tuple)) and p and all(
        isinstance(q, (str, os.PathLike, Recording)) for q in p
    ):
        return [q.path if isinstance(q, Recording) else os.fspath(q) for q in p]
    return None


def modes(
    x: Any,
    responses: Optional[ArrayLike] = None,
    fs: Optional[float] = None,
    method: str = "peak",
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    max_modes: Optional[int] = None,
    *,
    input: Optional[Union[str, int]] = None,
    output: Optional[Sequence[Union[str, int]]] = None,
    include_mains: bool = False,
    mains_hz: Optional[Sequence[float]] = None,
    min_prominence: Optional[float] = None,
    noise_factor: Optional[float] = None,
    min_coherence: Optional[float] = None,
    min_separation: Optional[float] = None,
    indicator: str = "svd",
    estimator: str = "h1",
    window: str = "none",
    orders: Optional[Tuple[int, int]] = None,
    band: Optional[Tuple[float, float]] = None,
    select: Optional[Sequence[float]] = None,
    poles: bool = False,
    freq_tol: Optional[float] = None,
    zeta_tol: Optional[float] = None,
    mac_tol: Optional[float] = None,
    compare: Any = None,
    names: Optional[Sequence[str]] = None,
    units: Optional[Sequence[str]] = None,
) -> ModesResult:
    """Modal parameters (natural frequency, damping ratio, mode shape), as ``modalkit modes``.

    By peak picking (the textbook's method: a peak indicator over the outputs, quality
    gates, half-power and single-mode-fit damping, MAC) or by the LSCF multi-mode fit
    (poles over model orders, stabilization, automatic selection, LSFD shapes).

    Parameters
    ----------
    x : FrfResult, array_like, Recording, str or sequence of str
        What to analyse:

        - an :class:`FrfResult` from :func:`frf` in this process (as ``modes`` on an FRF file);
        - the force channel (1-D) with ``responses``, or a :class:`Recording` with
          ``input`` (the FRF step runs first, hits detected as :func:`frf` does);
        - a path or a list of paths: recordings (give ``input``, ``output``), or FRF files
          (``modalkit frf --out`` CSV, UFF 58 FRFs), several combined when they share the
          frequency grid.
    responses : array_like, optional
        The response channels when ``x`` is the force array: 1-D or 2-D (responses, samples).
    fs : float, optional
        Sample rate, Hz, with arrays.
    method : {'peak', 'lscf'}, optional
        Peak picking (default) or the LSCF fit.
    fmin, fmax : float, optional
        Frequency range searched, Hz (default: from the first line above 0 Hz to the last).
        With ``method='lscf'`` they set the band fitted unless ``band`` is given.
    max_modes : int, optional
        At most this many modes (the most prominent peaks).
    input : str or int, optional
        The force channel (name or 1-based number) of a Recording or of recording files;
        for FRF files, the input they must have been measured with.
    output : sequence of str or int, optional
        Response channels (default: every channel but the input); for FRF files, the
        outputs kept.
    include_mains : bool, optional
        Report peaks on mains lines (50/60 Hz and harmonics) as modes, with a warning.
    mains_hz : sequence of float, optional
        Mains base frequencies whose harmonics are flagged (default 50 and 60 Hz).
    min_prominence : float, optional
        Minimum peak prominence, dB (default 6).
    noise_factor : float, optional
        A peak must stand this many times the local noise above its base (default 8).
    min_coherence : float, optional
        Coherence required at a peak, ignored with one average (default 0.6).
    min_separation : float, optional
        Minimum separation between peaks, Hz (default: 3 lines).
    indicator : {'svd', 'sum'}, optional
        Peak indicator over the outputs: first singular value, or sum of normalized
        magnitudes.
    estimator : {'h1', 'h2'}, optional
        FRF estimator for recordings.
    window : {'none', 'force-exponential', 'hann'}, optional
        Impact window for recordings (the exponential window's damping is removed).
    orders : (int, int), optional
        LSCF: lowest and highest model order.
    band : (float, float), optional
        LSCF: band fitted, Hz.
    select : sequence of float, optional
        LSCF: the stable poles nearest these frequencies instead of the automatic choice.
    poles : bool, optional
        LSCF: list every pole of every order (``poles``).
    freq_tol, zeta_tol, mac_tol : float, optional
        LSCF stabilization tolerances (frequency, damping, 1 - MAC between orders).
    compare : str or path, optional
        A baseline ``modes`` JSON document (``modalkit modes --json`` output): MAC and
        frequency shift per mode, shifts beyond 10 % flagged.
    names, units : sequence of str, optional
        With arrays: names and units of [force, *responses].

    Returns
    -------
    ModesResult
        ``modes``, ``candidates``, ``mac``, ``outputs``, ``settings``, ``warnings``, ...
        (the fields of ``modalkit modes --json``).

    Raises
    ------
    AnalysisError
        No hit found on the force channel, or no usable hit.
    InputError, SettingError
        Shapes, NaN, unknown channels, files that are neither recordings nor FRF files,
        settings that do not go together.

    Examples
    --------
    >>> rec = modalkit.read("data/hammer_3dof.csv")              # doctest: +SKIP
    >>> m = modalkit.modes(rec, input="force")                   # doctest: +SKIP
    >>> [round(mode["frequency_hz"], 2) for mode in m.modes]     # doctest: +SKIP
    [19.23, 43.3, 61.24]
    >>> m2 = modalkit.modes(modalkit.frf(rec, input="force"))    # doctest: +SKIP
    """
    import os

    outs = None if output is None else [
        _selector(c, "output") for c in ([output] if isinstance(output, (str, int)) else output)
    ]
    inp = None if input is None else _selector(input, "input")
    kw: Dict[str, Any] = dict(
        input=inp,
        outputs=outs,
        method=str(method),
        fmin=None if fmin is None else float(fmin),
        fmax=None if fmax is None else float(fmax),
        max_modes=_int_or_none("max_modes", max_modes),
        include_mains=bool(include_mains),
        mains_hz=None if mains_hz is None else [float(m) for m in mains_hz],
        min_prominence=None if min_prominence is None else float(min_prominence),
        noise_factor=None if noise_factor is None else float(noise_factor),
        min_coherence=None if min_coherence is None else float(min_coherence),
        min_separation=None if min_separation is None else float(min_separation),
        indicator=str(indicator),
        estimator=str(estimator),
        window=str(window),
        orders=None if orders is None else (int(orders[0]), int(orders[1])),
        band=None if band is None else (float(band[0]), float(band[1])),
        select=None if select is None else [float(f) for f in select],
        poles=bool(poles),
        freq_tol=None if freq_tol is None else float(freq_tol),
        zeta_tol=None if zeta_tol is None else float(zeta_tol),
        mac_tol=None if mac_tol is None else float(mac_tol),
        compare=None if compare is None else os.fspath(compare),
    )
    # Recordings: every channel but the input is a response unless `output` says otherwise
    # (the CLI asks for --output; the Python default is frf()'s).
    all_outputs = ["all"] if outs is None else outs
    if isinstance(x, FrfResult):
        if responses is not None:
            raise _error(InputError, "`responses` goes with a force array, not an FrfResult")
        native = x.__dict__.get("_frf")
        if native is None:
            raise _error(
                InputError,
                "this FrfResult has no FRF data in this process (it was pickled, e.g. sent by "
                "Dask); modes needs the result of frf() itself",
                "call modes() where frf() ran, or save the FRF with the CLI's `frf --out` and "
                "give that file",
            )
        doc = _modalkit.modes(frf=native, **kw)
    elif isinstance(x, Recording):
        if responses is not None:
            raise _error(
                InputError,
                "give either a Recording (with `input`, `output`) or `force` and `responses` arrays",
            )
        if input is None:
            raise _error(SettingError, "`input` is missing", "name the force channel, e.g. input='force'")
        a, fs, names, units, _ = _samples(x, fs, names, units)
        kw["outputs"] = all_outputs
        doc = _modalkit.modes(x=a, fs=fs, names=names, units=units, **kw)
    elif responses is None and _paths(x) is not None:
        if input is not None:
            kw["outputs"] = all_outputs
        doc = _modalkit.modes(paths=_paths(x), **kw)
    else:
        if responses is None:
            raise _error(
                InputError,
                "`responses` is missing",
                "modes(force, responses, fs), modes(recording, input=...), modes(frf_result) "
                "or modes(paths)",
            )
        a, fs, names, units = _force_responses(x, responses, fs, names, units)
        kw["input"] = "1" if input is None else kw["input"]
        kw["outputs"] = all_outputs
        doc = _modalkit.modes(x=a, fs=fs, names=names, units=units, **kw)
    _warn(doc)
    return ModesResult(doc)


def report(
    paths: Any,
    out_dir: Any = None,
    *,
    force: bool = False,
    input: Optional[Union[str, int]] = None,
    output: Optional[Sequence[Union[str, int]]] = None,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    window: Any = "hann",
    max_lag: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    max_modes: Optional[int] = None,
) -> ReportResult:
    """The whole pipeline on a test's recordings, as ``modalkit report``.

    Runs the checks, statistics, PSDs, a spectrogram and the autocorrelation on every
    recording; with a force channel the FRF with its hit log, peak picking and the LSCF
    fit; with a single ringing channel a damping analysis; on a long record without a force
    channel operational modal analysis. The report says what it chose and why (``plan``).

    Parameters
    ----------
    paths : str, path, Recording or sequence of them
        The recording files of one test (CSV, WAV, UFF 58/58b, LVM), e.g. one per hit. A
        Recording stands for the file it was read from.
    out_dir : str or path, optional
        Write the report folder here (``report.html``, ``report.json``, ``report.md``, the
        plots as SVG, a CSV per FRF). It must not exist, or be an empty folder; with
        ``force``, a previous report is replaced. Default: nothing is written.
    force : bool, optional
        Replace an existing report folder (only one that holds a previous report).
    input : str or int, optional
        The force channel of the FRF step (default: recognized by unit, name or shape).
    output : sequence of str or int, optional
        The response channels of the FRF step (default: every other channel).
    nperseg, noverlap, nfft : int, optional
        Welch settings of the PSDs (default: chosen from the record length, as :func:`psd`).
    window : str, optional
        Window of the PSDs and the spectrogram.
    max_lag : float, optional
        Maximum autocorrelation lag, s.
    band : (float, float), optional
        Band-pass (Hz) around one mode before the damping analysis.
    fmin, fmax : float, optional
        Frequency range for peak picking, Hz.
    max_modes : int, optional
        At most this many modes.

    Returns
    -------
    ReportResult
        The fields of ``report.json``, and ``out_dir``.

    Raises
    ------
    OutputError
        ``out_dir`` exists and is not empty (or, with ``force``, not a previous report).
        Checked before any work is done; nothing there is changed.
    InputError, SettingError
        A file that cannot be read, a folder that holds an input, unknown channels, bad
        settings.

    Examples
    --------
    >>> r = modalkit.report(["data/hammer_3dof.csv"], "my-report")   # doctest: +SKIP
    >>> [round(m["frequency_hz"], 3) for m in r.modes["modes"]]       # doctest: +SKIP
    [19.233, 43.297, 61.24]
    """
    import os

    files = _paths(paths)
    if files is None:
        raise _error(
            InputError,
            f"`paths` must be a path or a sequence of paths, got {type(paths).__name__}",
            "report on files, e.g. report(['test.csv'], 'my-report')",
        )
    outs = None if output is None else [
        _selector(c, "output") for c in ([output] if isinstance(output, (str, int)) else output)
    ]
    doc = _modalkit.report(
        files,
        None if out_dir is None else os.fspath(out_dir),
        bool(force),
        None if input is None else _selector(input, "input"),
        outs,
        _int_or_none("nperseg", nperseg),
        _int_or_none("noverlap", noverlap),
        _int_or_none("nfft", nfft),
        _window(window),
        None if max_lag is None else float(max_lag),
        None if band is None else (float(band[0]), float(band[1])),
        None if fmin is None else float(fmin),
        None if fmax is None else float(fmax),
        _int_or_none("max_modes", max_modes),
    )
    doc["out_dir"] = None if out_dir is None else os.fspath(out_dir)
    _warn(doc)
    return ReportResult(doc)
