//! The output and input policy, and atomic saves that keep permissions and clean up after a
//! killed save.

use std::os::unix::fs::PermissionsExt as _;
use std::path::Path;

use facade_core::{
    InputError, OutputError, OutputState, check_output, check_outputs, open_input, read_input,
};

fn mkfifo(path: &Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo");
    assert!(ok.success());
}

#[test]
fn outputs_follow_one_policy() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("photo.png");
    std::fs::write(&input, b"photo").unwrap();
    let out = dir.path().join("out.facade");
    assert_eq!(check_output(&out, &[&input], false), Ok(OutputState::New));
    std::fs::write(&out, b"old").unwrap();
    assert!(matches!(
        check_output(&out, &[&input], false),
        Err(OutputError::Exists { .. })
    ));
    assert_eq!(
        check_output(&out, &[&input], true),
        Ok(OutputState::Replaced)
    );
    // An input is never an output, even with --force and under another name.
    assert!(matches!(
        check_output(&input, &[&input], true),
        Err(OutputError::IsInput { .. })
    ));
    let hard = dir.path().join("same.png");
    std::fs::hard_link(&input, &hard).unwrap();
    assert!(matches!(
        check_output(&hard, &[&input], true),
        Err(OutputError::IsInput { .. })
    ));
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    let e = check_output(&fifo, &[], true).unwrap_err();
    assert!(e.to_string().contains("FIFO"), "{e}");
    assert!(matches!(
        check_output(dir.path(), &[], true),
        Err(OutputError::NotRegular { .. })
    ));
    assert!(matches!(
        check_output(Path::new("/dev/null"), &[], true),
        Err(OutputError::NotRegular {
            kind: "a device",
            ..
        })
    ));
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&out, &link).unwrap();
    assert!(matches!(
        check_output(&link, &[], true),
        Err(OutputError::Symlink { .. })
    ));
    let nowhere = dir.path().join("missing/out.png");
    assert!(matches!(
        check_output(&nowhere, &[], true),
        Err(OutputError::NoFolder { .. })
    ));
    let twice = check_outputs(&[&out, &dir.path().join("./out.facade")], &[], true);
    assert!(
        matches!(twice, Err(OutputError::Duplicate { .. })),
        "{twice:?}"
    );
}

#[test]
fn inputs_must_be_regular_files_within_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.png");
    mkfifo(&fifo);
    // Must not block: the FIFO is refused from its metadata alone.
    assert!(matches!(
        open_input(&fifo, 1 << 20),
        Err(InputError::NotRegular { .. })
    ));
    assert!(matches!(
        open_input(Path::new("/dev/zero"), 1 << 20),
        Err(InputError::NotRegular { .. })
    ));
    let big = dir.path().join("big.bin");
    std::fs::write(&big, vec![0u8; 2048]).unwrap();
    assert!(matches!(
        open_input(&big, 1024),
        Err(InputError::TooLarge { size: 2048, .. })
    ));
    assert_eq!(open_input(&big, 4096).map(|(_, n)| n).ok(), Some(2048));
    assert!(matches!(
        open_input(&dir.path().join("none"), 10),
        Err(InputError::Open { .. })
    ));
    // Reading follows the same policy and gives the whole file.
    std::fs::write(&big, (0..2048u32).map(|i| i as u8).collect::<Vec<_>>()).unwrap();
    let bytes = read_input(&big, 2048).expect("at the limit");
    assert_eq!(bytes.len(), 2048);
    assert_eq!((bytes[0], bytes[255], bytes[2047]), (0, 255, 255));
    assert!(matches!(
        read_input(&big, 2047),
        Err(InputError::TooLarge { size: 2048, .. })
    ));
    assert!(matches!(
        read_input(&fifo, 1 << 20),
        Err(InputError::NotRegular { .. })
    ));
}

#[test]
fn saves_keep_permissions_and_remove_stale_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("doc.facade");
    std::fs::write(&path, b"old").unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
    // A save killed mid-way by a process that no longer exists left its temporary behind.
    let stale = dir.path().join(".doc.facade.4194999.0.tmp");
    std::fs::write(&stale, b"half").unwrap();
    let unrelated = dir.path().join(".other.facade.4194999.0.tmp");
    std::fs::write(&unrelated, b"keep").unwrap();
    facade_core::write_atomic(&path, b"new").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"new");
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600, "permissions changed to {mode:o}");
    assert!(!stale.exists(), "stale temporary left behind");
    assert!(unrelated.exists(), "another file's temporary was removed");
}

#[test]
fn a_jpeg_without_its_end_marker_near_its_end_is_truncated() {
    use facade_core::{JPEG_TAIL_BYTES, jpeg_bytes_truncated};
    let mut whole = vec![0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10];
    whole.extend(std::iter::repeat_n(0x55, 1000));
    whole.extend([0xFF, 0xD9]);
    assert!(!jpeg_bytes_truncated(&whole));
    // Cut anywhere before the marker: truncated.
    for cut in [2, 3, 500, whole.len() - 1] {
        assert!(jpeg_bytes_truncated(&whole[..cut]), "cut at {cut}");
    }
    // A trailer after the marker (multi-picture data) within the tail is fine; one longer
    // than the tail hides the marker, which is then taken as missing.
    let mut trailed = whole.clone();
    trailed.extend(std::iter::repeat_n(0x11, 4096));
    assert!(!jpeg_bytes_truncated(&trailed));
    trailed.extend(std::iter::repeat_n(0x11, JPEG_TAIL_BYTES as usize));
    assert!(jpeg_bytes_truncated(&trailed));
    // Not a JPEG (no SOI), empty, one byte: never called truncated here (other formats and
    // the decoder's own errors cover them).
    for other in [&b"\x89PNG\r\n"[..], &[], &[0xFF]] {
        assert!(!jpeg_bytes_truncated(other));
    }
    // The SOI's own bytes are not taken as the end marker: FF D8 D9 is cut.
    assert!(jpeg_bytes_truncated(&[0xFF, 0xD8, 0xD9]));
}
