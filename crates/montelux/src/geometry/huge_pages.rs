//! Large arrays of the BVH build on transparent huge pages: Linux maps anonymous memory
//! 4 KiB at a time on first touch unless a range is marked `MADV_HUGEPAGE` (the usual
//! `madvise` THP mode), and at a few hundred MiB per build of 2M triangles those page
//! faults were ~10 % of the build's CPU time. Marked ranges fault 2 MiB at a time. Only
//! the 2 MiB-aligned interior of an allocation is marked; elsewhere (other systems, THP
//! off, small arrays) this does nothing, and it never changes what is stored.

/// Arrays smaller than this stay on ordinary pages.
const MIN_BYTES: usize = 4 << 20;

/// An empty vector with room for `n` elements, its memory marked for huge pages.
pub(crate) fn vec_with_capacity<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    advise(v.as_ptr().cast::<u8>(), n.saturating_mul(std::mem::size_of::<T>()));
    v
}

/// Mark the 2 MiB pages inside [ptr, ptr + len) (not yet touched) for huge pages.
fn advise(ptr: *const u8, len: usize) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        if len < MIN_BYTES {
            return;
        }
        let start = (ptr as usize).next_multiple_of(HUGE);
        let end = (ptr as usize + len) & !(HUGE - 1);
        if end > start {
            // SAFETY: the range lies inside one live allocation of ours; MADV_HUGEPAGE
            // only changes how its pages are backed, never their contents. A failure (THP
            // not built in) leaves ordinary pages, which is fine.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, len);
}
