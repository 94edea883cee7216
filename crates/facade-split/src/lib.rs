//! facade-split: gradient-projection split detection. Not built yet (issue 3); this crate has no API so far.
