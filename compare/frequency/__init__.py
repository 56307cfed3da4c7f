"""Frequency-domain comparison: JSBSim sweeps, H1 estimates and Bode fits against the linear model.

* :mod:`.excitation` -- multisines, chirps and sinestreams sized from the linear model's modes;
* :mod:`.freqresp` -- H1 frequency-response estimates with coherence (scipy.signal spectra);
* :mod:`.bodefit` -- the linear model's transfer-function structure fitted to an estimate;
* :mod:`.validation` -- every channel flown, estimated, fitted and compared (:func:`validate`);
* :mod:`.curves` -- the Bode/Nichols curves of a channel as arrays (the report draws them).
"""
