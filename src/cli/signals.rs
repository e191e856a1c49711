//! SIGINT, SIGTERM and SIGHUP: remove the temporary output being written, then end as the
//! signal would have ended the program.
//!
//! The signals are blocked in every thread and taken by one thread in `sigwait`, so the
//! clean-up runs as ordinary code (no async-signal-safety limits).

/// Installs the handling. Call first in `main`, before any other thread is started (threads
/// inherit the blocked signals).
#[cfg(unix)]
pub fn install() {
    // SAFETY: plain libc calls on a local, initialized signal set; the set is moved into the
    // waiting thread by value.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaddset(&mut set, sig);
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        let spawned = std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                let mut sig: libc::c_int = 0;
                if libc::sigwait(&set, &mut sig) != 0 {
                    return;
                }
                // A file being created in a folder being removed can make one pass fail.
                for _ in 0..5 {
                    modalkit::output::remove_pending_temp_paths();
                    if modalkit::output::pending_temp_paths()
                        .iter()
                        .all(|p| std::fs::symlink_metadata(p).is_err())
                    {
                        break;
                    }
                }
                libc::signal(sig, libc::SIG_DFL);
                libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
                libc::raise(sig);
                libc::_exit(128 + sig);
            });
        if spawned.is_err() {
            // No thread: let the signals act as before rather than be ignored.
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        }
    }
}

#[cfg(not(unix))]
pub fn install() {}
