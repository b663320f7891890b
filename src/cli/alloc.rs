//! The binary's allocator: mimalloc, and a clean end where it refuses memory. The budget's
//! checks (`ridelab::budget`) refuse what they can size before it is allocated; an allocation
//! that still fails (an address-space limit the allocator's own reservations ran into, a
//! cgroup filled by another process) ends the run with exit 2 and one line, its temporary files
//! removed, instead of Rust's abort (134) or a panic deadlocked printing its backtrace.

use std::alloc::{GlobalAlloc, Layout};

/// mimalloc, ending the run cleanly where it returns no memory.
pub(crate) struct Refusing;

// SAFETY: every call is mimalloc's, with the same arguments; a null result never returns.
unsafe impl GlobalAlloc for Refusing {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract, passed on
        let p = unsafe { mimalloc::MiMalloc.alloc(layout) };
        if p.is_null() {
            refused(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for alloc
        let p = unsafe { mimalloc::MiMalloc.alloc_zeroed(layout) };
        if p.is_null() {
            refused(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from this allocator with this layout
        unsafe { mimalloc::MiMalloc.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as for dealloc
        let p = unsafe { mimalloc::MiMalloc.realloc(ptr, layout, new_size) };
        if p.is_null() {
            refused(new_size);
        }
        p
    }
}

/// Ends the process: one line on stderr (the size in a stack buffer: nothing may allocate
/// here), the outputs' temporary files removed, exit 2.
#[cold]
fn refused(bytes: usize) -> ! {
    ridelab::atomic::remove_unfinished();
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    let mut n = bytes;
    loop {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    let parts: [&[u8]; 3] = [
        b"ridelab: error: out of memory: an allocation of ",
        &digits[at..],
        b" bytes was refused (by ulimit -v / -d, the cgroup's memory limit or the machine); \
          make the request smaller (fewer points, outputs or a shorter run) or give the run \
          more memory\n",
    ];
    for part in parts {
        write_stderr(part);
    }
    exit_now(2)
}

#[cfg(target_os = "linux")]
fn write_stderr(bytes: &[u8]) {
    // SAFETY: a valid buffer; write(2) allocates nothing
    unsafe { libc::write(2, bytes.as_ptr().cast(), bytes.len()) };
}

#[cfg(target_os = "linux")]
fn exit_now(code: i32) -> ! {
    // SAFETY: _exit ends the process at once, running nothing that could allocate
    unsafe { libc::_exit(code) }
}

#[cfg(not(target_os = "linux"))]
fn write_stderr(_: &[u8]) {}

#[cfg(not(target_os = "linux"))]
fn exit_now(_: i32) -> ! {
    std::process::abort()
}
