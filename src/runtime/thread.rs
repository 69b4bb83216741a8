//! The step thread's OS plumbing both nodes share: the eventfd a step uses to wake an
//! async task without locking, and the scheduling requests (timer slack, CPU pinning,
//! SCHED_FIFO) of a real-time thread.

/// A Linux eventfd used as a wait-free "data ready" signal to an async task.
#[derive(Debug)]
pub struct EventFd(std::os::fd::OwnedFd);

impl EventFd {
    pub fn new() -> std::io::Result<Self> {
        use std::os::fd::FromRawFd;
        // SAFETY: plain system call; the result is checked before use.
        let fd = unsafe { libc::eventfd(0, libc::EFD_NONBLOCK | libc::EFD_CLOEXEC) };
        if fd < 0 {
            return Err(std::io::Error::last_os_error());
        }
        // SAFETY: fd is a fresh descriptor we own.
        Ok(EventFd(unsafe { std::os::fd::OwnedFd::from_raw_fd(fd) }))
    }

    /// Adds 1 to the counter (one syscall, no allocation, never blocks).
    pub fn signal(&self) {
        use std::os::fd::AsRawFd;
        let one: u64 = 1;
        // SAFETY: writes 8 bytes from a valid u64 to our descriptor.
        unsafe { libc::write(self.0.as_raw_fd(), (&one as *const u64).cast(), 8) };
    }

    /// Resets the counter; returns false when nothing was signalled.
    pub fn drain(&self) -> bool {
        use std::os::fd::AsRawFd;
        let mut v: u64 = 0;
        // SAFETY: reads 8 bytes into a valid u64 from our descriptor.
        let n = unsafe { libc::read(self.0.as_raw_fd(), (&mut v as *mut u64).cast(), 8) };
        n == 8
    }

    pub fn try_clone(&self) -> std::io::Result<Self> {
        Ok(EventFd(self.0.try_clone()?))
    }
}

impl std::os::fd::AsRawFd for EventFd {
    fn as_raw_fd(&self) -> std::os::fd::RawFd {
        self.0.as_raw_fd()
    }
}

/// Scheduling requests for the step thread; failures are reported, not fatal.
pub fn configure_thread(rt_priority: i32, cpu: i32) -> Vec<String> {
    let mut notes = Vec::new();
    // Default timer slack (50 us) would add that much to every wake-up.
    // SAFETY: prctl with an integer argument only affects this thread.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) };
    if cpu >= 0 {
        // SAFETY: cpu_set_t is plain data; CPU_SET writes within it (cpu < 1024).
        let rc = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu as usize, &mut set);
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
        };
        if rc != 0 {
            notes.push(format!(
                "step_cpu {cpu}: sched_setaffinity failed: {}",
                std::io::Error::last_os_error()
            ));
        }
    }
    if rt_priority > 0 {
        let param = libc::sched_param {
            sched_priority: rt_priority,
        };
        // SAFETY: valid pointer to a sched_param for the calling thread.
        let rc =
            unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
        if rc != 0 {
            notes.push(format!(
                "rt_priority {rt_priority}: SCHED_FIFO refused ({}); running with normal scheduling",
                std::io::Error::from_raw_os_error(rc)
            ));
        }
    }
    notes
}
