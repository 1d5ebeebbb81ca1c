//! The byte format of serialized FMU states.
//!
//! ```text
//! magic "FMU2STAT" | format version u32 | GUID length u32 | GUID bytes
//! | layout hash u64 | payload length u64 | payload
//! | FNV-1a 64 checksum of everything before
//! ```
//! All numbers little-endian. The layout hash is the model's
//! [`VarTable::LAYOUT_HASH`](crate::VarTable::LAYOUT_HASH), a hash of its
//! variables' names, types and value references generated from the
//! modelDescription at build time. A buffer that is truncated, corrupted, of
//! another format version, of another model (GUID) or written by a build with
//! another variable layout is refused with a reason.
//!
//! The checksum catches corruption, not forgery: it has no key. Whatever a
//! buffer holds is therefore checked as at initialization when it is restored
//! (`Instance::deserialize`, which re-prepares the model from the saved variables and hands it the saved state through `Model::set_state`).

const MAGIC: &[u8; 8] = b"FMU2STAT";
/// The format written and read: 2, with the layout hash (a version 1 buffer,
/// without it, is refused by its version).
pub const FORMAT_VERSION: u32 = 2;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateError {
    Truncated,
    BadMagic,
    Version(u32),
    OtherModel(String),
    /// Written by a build whose variable layout differs: (the state's, this build's).
    Layout(u64, u64),
    Checksum,
    Invalid(String),
}

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Truncated => write!(f, "the buffer is truncated"),
            Self::BadMagic => write!(f, "the buffer is not a serialized FMU state"),
            Self::Version(v) => {
                write!(
                    f,
                    "state format version {v} is not supported (this FMU writes {FORMAT_VERSION})"
                )
            }
            Self::OtherModel(g) => write!(f, "the state belongs to another model (GUID {g})"),
            Self::Layout(saved, this) => write!(
                f,
                "the state was written by a build of this FMU with another variable layout \
                 (layout hash {saved:#018x}, this build's is {this:#018x}): its variables \
                 cannot be restored here"
            ),
            Self::Checksum => write!(f, "the checksum does not match: the buffer is corrupted"),
            Self::Invalid(s) => write!(f, "invalid state content: {s}"),
        }
    }
}

/// Appends little-endian values to a byte buffer.
#[derive(Default)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn f64(&mut self, v: &f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.f64(x);
        }
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: &i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn bool(&mut self, v: &bool) {
        self.buf.push(*v as u8);
    }
    pub fn str(&mut self, v: &str) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v.as_bytes());
    }
}

/// Reads what a [`StateWriter`] wrote, refusing to run past the end.
pub struct StateReader<'a> {
    buf: &'a [u8],
}

impl<'a> StateReader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Self { buf }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        if self.buf.len() < n {
            return Err(StateError::Truncated);
        }
        let (a, b) = self.buf.split_at(n);
        self.buf = b;
        Ok(a)
    }
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn f64s<const N: usize>(&mut self) -> Result<[f64; N], StateError> {
        let mut a = [0.0; N];
        for x in &mut a {
            *x = self.f64()?;
        }
        Ok(a)
    }
    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn u32(&mut self) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn i32(&mut self) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(StateError::Invalid(format!("boolean byte {b}"))),
        }
    }
    pub fn string(&mut self) -> Result<String, StateError> {
        let n = self.u64()?;
        if n > self.buf.len() as u64 {
            return Err(StateError::Truncated);
        }
        let b = self.take(n as usize)?;
        String::from_utf8(b.to_vec()).map_err(|_| StateError::Invalid("string is not UTF-8".into()))
    }
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
}

/// FNV-1a, 64 bit, fed in pieces: a dependency-free hash good enough to catch
/// corruption (the state checksum, the models' fingerprints of loaded files).
/// `fmu_codegen` computes the layout hash with the same function at build time
/// (its tests check that the two agree).
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    /// The hash of nothing (the FNV-1a 64 offset basis).
    pub const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    /// Feeds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Feeds the little-endian bytes of `x`'s bit pattern.
    pub fn write_f64(&mut self, x: f64) {
        self.write(&x.to_bits().to_le_bytes());
    }
    /// The hash of everything fed so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// FNV-1a 64 of `data` (see [`Fnv1a`]).
pub fn fnv1a(data: &[u8]) -> u64 {
    let mut h = Fnv1a::new();
    h.write(data);
    h.finish()
}

/// Frames a payload with the header (model GUID, variable layout hash) and checksum.
pub fn frame(guid: &str, layout: u64, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 48);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&layout.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let c = fnv1a(&out);
    out.extend_from_slice(&c.to_le_bytes());
    out
}

/// Checks the header and checksum and returns the payload.
pub fn unframe<'a>(guid: &str, layout: u64, buf: &'a [u8]) -> Result<&'a [u8], StateError> {
    let mut r = StateReader::new(buf);
    if r.take(8)? != MAGIC {
        return Err(StateError::BadMagic);
    }
    let version = r.u32()?;
    // Another version's header may be laid out differently: read no further.
    if version != FORMAT_VERSION {
        return Err(StateError::Version(version));
    }
    let glen = r.u32()? as usize;
    if glen > r.buf.len() {
        return Err(StateError::Truncated);
    }
    let g = r.take(glen)?;
    let saved_layout = r.u64()?;
    let plen = r.u64()?;
    if plen > r.buf.len() as u64 {
        return Err(StateError::Truncated);
    }
    let payload = r.take(plen as usize)?;
    let body_len = buf.len() - r.buf.len();
    let c = r.u64()?;
    if !r.is_empty() {
        return Err(StateError::Invalid(
            "trailing bytes after the checksum".into(),
        ));
    }
    if fnv1a(&buf[..body_len]) != c {
        return Err(StateError::Checksum);
    }
    if g != guid.as_bytes() {
        return Err(StateError::OtherModel(crate::excerpt(
            &String::from_utf8_lossy(g),
        )));
    }
    if saved_layout != layout {
        return Err(StateError::Layout(saved_layout, layout));
    }
    Ok(payload)
}

impl StateWriter {
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_gives_the_published_values_whole_or_in_pieces() {
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
        let mut h = Fnv1a::default();
        h.write(b"foo");
        h.write(b"");
        h.write(b"bar");
        assert_eq!(h.finish(), fnv1a(b"foobar"));
        let mut x = Fnv1a::new();
        x.write_f64(-1.5);
        assert_eq!(x.finish(), fnv1a(&(-1.5f64).to_bits().to_le_bytes()));
    }

    fn sample() -> Vec<u8> {
        let mut w = StateWriter::default();
        w.f64(&1.5);
        w.str("wind.csv");
        w.bool(&true);
        frame("{abc}", 0x1234, &w.into_bytes())
    }

    #[test]
    fn round_trip() {
        let buf = sample();
        let p = unframe("{abc}", 0x1234, &buf).unwrap();
        let mut r = StateReader::new(p);
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.string().unwrap(), "wind.csv");
        assert!(r.bool().unwrap());
        assert!(r.is_empty());
    }

    #[test]
    fn every_truncation_and_every_flipped_byte_is_refused() {
        let buf = sample();
        for n in 0..buf.len() {
            assert!(
                unframe("{abc}", 0x1234, &buf[..n]).is_err(),
                "truncated to {n}"
            );
        }
        for i in 0..buf.len() {
            let mut b = buf.clone();
            b[i] ^= 0x5a;
            assert!(unframe("{abc}", 0x1234, &b).is_err(), "flipped byte {i}");
        }
    }

    #[test]
    fn another_model_is_refused() {
        assert_eq!(
            unframe("{xyz}", 0x1234, &sample()),
            Err(StateError::OtherModel("\"{abc}\"".into()))
        );
    }

    #[test]
    fn a_state_of_another_variable_layout_is_refused() {
        let e = unframe("{abc}", 0x9999, &sample()).unwrap_err();
        assert_eq!(e, StateError::Layout(0x1234, 0x9999));
        let shown = e.to_string();
        assert!(
            shown.contains("another variable layout")
                && shown.contains("0x0000000000001234")
                && shown.contains("0x0000000000009999"),
            "{shown}"
        );
    }

    #[test]
    fn a_state_of_format_version_1_is_refused_by_its_version() {
        // A version 1 buffer: no layout hash after the GUID.
        let mut v1 = Vec::new();
        v1.extend_from_slice(MAGIC);
        v1.extend_from_slice(&1u32.to_le_bytes());
        v1.extend_from_slice(&5u32.to_le_bytes());
        v1.extend_from_slice(b"{abc}");
        v1.extend_from_slice(&0u64.to_le_bytes());
        let c = fnv1a(&v1);
        v1.extend_from_slice(&c.to_le_bytes());
        let e = unframe("{abc}", 0x1234, &v1).unwrap_err();
        assert_eq!(e, StateError::Version(1));
        assert!(e.to_string().contains("this FMU writes 2"), "{e}");
    }
}
