//! Out of memory is a message and exit code 2, never an abort with a backtrace.
//!
//! The `noisefield` binary installs [`ExitOnOom`] as its global allocator: it is the system
//! allocator, except that an allocation the system refuses ends the program with one line on
//! stderr. The big buffers whose size the user chose are allocated inside [`fallible`], where a
//! refusal is returned as a null pointer instead, so the caller can name what did not fit
//! ([`crate::fill::zeroed`]).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Write;

thread_local! {
    /// Whether this thread is inside [`fallible`].
    static FALLIBLE: Cell<bool> = const { Cell::new(false) };
}

/// Run `f` with failed allocations returned as null (for callers that check), not ended.
pub fn fallible<T>(f: impl FnOnce() -> T) -> T {
    let before = FALLIBLE.with(|c| c.replace(true));
    let out = f();
    FALLIBLE.with(|c| c.set(before));
    out
}

/// The system allocator; a refused allocation outside [`fallible`] prints a message naming
/// the size and exits with code 2.
pub struct ExitOnOom;

impl ExitOnOom {
    fn check(&self, p: *mut u8, size: usize) -> *mut u8 {
        if p.is_null() && !FALLIBLE.with(|c| c.get()) {
            out_of_memory(size);
        }
        p
    }
}

// SAFETY: every method forwards to `System` with the same arguments; only a null result is
// acted on.
unsafe impl GlobalAlloc for ExitOnOom {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        self.check(unsafe { System.alloc(layout) }, layout.size())
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        self.check(unsafe { System.alloc_zeroed(layout) }, layout.size())
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        self.check(unsafe { System.realloc(ptr, layout, new_size) }, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The message, written without allocating (the allocator has just said no), then exit 2.
fn out_of_memory(size: usize) -> ! {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    let mut n = size;
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(b"noisefield: error: out of memory: the system refused ");
    let _ = err.write_all(&digits[i..]);
    let _ = err.write_all(
        b" bytes; ask for less (a smaller --size or fewer --frames, tiles with --origin) or \
          lower --max-memory to be told before the work starts\n",
    );
    std::process::exit(2)
}
