//! facade-render: the wgpu renderer. Not built yet (issue 4); this crate has no API so far.
