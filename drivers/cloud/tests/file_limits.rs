//! Files are read only when they are regular files, and never past the limit: a FIFO, a device
//! or a directory is refused at once with an error that says what it is, before any byte is
//! read (so nothing waits for a writer or streams zeros forever).

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use rosie_cloud::{ReadError, ReadOptions, read_cloud};

fn not_a_file(path: &Path) -> &'static str {
    match read_cloud(path) {
        Err(ReadError::NotAFile { kind, .. }) => kind,
        other => panic!("{}: {other:?}", path.display()),
    }
}

#[cfg(unix)]
#[test]
fn dev_zero_is_refused_at_once_not_read_until_memory_runs_out() {
    let start = Instant::now();
    assert_eq!(not_a_file(Path::new("/dev/zero")), "a character device");
    assert!(start.elapsed() < Duration::from_secs(5));
    let e = read_cloud(Path::new("/dev/zero")).unwrap_err().to_string();
    assert_eq!(
        e,
        "/dev/zero: is a character device, not a regular file; point clouds are read from \
         regular files"
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_waiting_for_a_writer() {
    let dir = std::env::temp_dir().join(format!("rosie-cloud-fifo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("cloud.pcd");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo on this machine");
        return;
    }
    assert_eq!(not_a_file(&fifo), "a FIFO (named pipe)");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_directory_is_refused() {
    assert_eq!(not_a_file(&std::env::temp_dir()), "a directory");
}

#[cfg(unix)]
#[test]
fn a_symlink_to_a_regular_file_is_read_and_one_to_a_device_refused() {
    let target = common::tmp("target.pcd", &common::pcd_binary());
    let link = target.with_file_name("link.pcd");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    assert_eq!(read_cloud(&link).unwrap().points.len(), 12);
    let dev = target.with_file_name("dev.pcd");
    let _ = std::fs::remove_file(&dev);
    std::os::unix::fs::symlink("/dev/zero", &dev).unwrap();
    assert_eq!(not_a_file(&dev), "a character device");
}

#[test]
fn a_file_longer_than_the_limit_is_read_only_to_the_limit() {
    // 64 KiB of a PCD's worth of text under a 1 KiB limit: refused, naming the limit.
    let mut big = common::pcd_ascii();
    big.resize(64 * 1024, b'\n');
    let path = common::tmp("long.pcd", &big);
    let e = ReadOptions { max_bytes: 1024 }.read(&path).unwrap_err();
    assert!(matches!(e, ReadError::TooLarge { limit: 1024, .. }), "{e}");
    assert!(
        e.to_string()
            .ends_with("holds more than 1024 bytes, the most a point-cloud file may hold here"),
        "{e}"
    );
}
