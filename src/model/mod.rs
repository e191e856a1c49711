//! Analytic SDOF/MDOF models and synthesis of recordings with known answers.
