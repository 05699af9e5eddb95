//! The chapter's X-4 model (eqs. 2–5 with the errata of notes §0), integrated with RK4.
