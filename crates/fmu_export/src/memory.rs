//! Fallible allocation of large buffers: a model's record or table sized by a
//! parameter or a file is taken with `try_reserve`, so that a failed
//! allocation becomes an error of the FMI call (fmi2Error with this message)
//! instead of an abort of the whole host process.

/// The message of a failed allocation of `bytes` bytes for `what`.
pub fn alloc_error(what: &str, bytes: usize) -> String {
    let mib = bytes as f64 / (1u64 << 20) as f64;
    format!("cannot allocate {what} ({bytes} bytes, {mib:.1} MiB): out of memory")
}

/// An empty vector with room for `n` elements, or the reason it cannot be had.
pub fn try_with_capacity<T>(what: &str, n: usize) -> Result<Vec<T>, String> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| alloc_error(what, n.saturating_mul(std::mem::size_of::<T>())))?;
    Ok(v)
}

/// `vec![value; n]`, fallibly.
pub fn try_vec<T: Clone>(what: &str, value: T, n: usize) -> Result<Vec<T>, String> {
    let mut v = try_with_capacity(what, n)?;
    v.resize(n, value);
    Ok(v)
}

/// Collects an iterator of known length into a vector allocated fallibly.
pub fn try_collect<T>(what: &str, it: impl ExactSizeIterator<Item = T>) -> Result<Vec<T>, String> {
    let mut v = try_with_capacity(what, it.len())?;
    v.extend(it);
    Ok(v)
}

/// Appends `x`, growing the vector fallibly (amortised doubling as `push`).
pub fn try_push<T>(what: &str, v: &mut Vec<T>, x: T) -> Result<(), String> {
    if v.len() == v.capacity() {
        let extra = v.len().max(4);
        v.try_reserve(extra).map_err(|_| {
            alloc_error(
                what,
                (v.len() + extra).saturating_mul(std::mem::size_of::<T>()),
            )
        })?;
    }
    v.push(x);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_allocation_is_an_error_not_an_abort() {
        let e = try_vec("the wind record", 0.0f64, usize::MAX / 16).unwrap_err();
        assert!(e.starts_with("cannot allocate the wind record ("), "{e}");
        assert!(e.ends_with("out of memory"), "{e}");
        let e = try_with_capacity::<u8>("a table", isize::MAX as usize).unwrap_err();
        assert!(e.contains("a table"), "{e}");
    }

    #[test]
    fn small_allocations_work() {
        assert_eq!(try_vec("x", 1u8, 3).unwrap(), vec![1, 1, 1]);
        assert_eq!(
            try_collect("x", (0..4).map(|i| i * 2)).unwrap(),
            vec![0, 2, 4, 6]
        );
        let mut v = Vec::new();
        for i in 0..100 {
            try_push("x", &mut v, i).unwrap();
        }
        assert_eq!(v.len(), 100);
    }
}
