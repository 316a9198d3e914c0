//! A Whitted ray tracer built on multic (not written yet; see the project's issues).
