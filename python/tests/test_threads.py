"""The same call from 4 Python threads at once gives the same results (the GIL is released
in the long work, so they also overlap)."""

import threading

import numpy as np

import modalkit


def test_four_threads_equal():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((3, 200_000))
    ref = modalkit.psd(x, 4096.0, nperseg=4096).psd
    ref_d = modalkit.damping(np.exp(-0.5 * np.arange(8000) / 1000) * np.cos(2 * np.pi * 12 * np.arange(8000) / 1000), 1000.0).zeta
    out = [None] * 4
    errors = []
    barrier = threading.Barrier(4)

    def work(i):
        try:
            barrier.wait()
            for _ in range(3):
                p = modalkit.psd(x, 4096.0, nperseg=4096).psd
                z = modalkit.damping(np.exp(-0.5 * np.arange(8000) / 1000) * np.cos(2 * np.pi * 12 * np.arange(8000) / 1000), 1000.0).zeta
            out[i] = (p, z)
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for p, z in out:
        assert np.array_equal(p, ref)
        assert z == ref_d
