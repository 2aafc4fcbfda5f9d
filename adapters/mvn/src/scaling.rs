//! Type 13: character scaling information (fact sheet §4.8): the null-pose
//! segment origins and the points on each segment.
//!
//! Layout: a segment count `S`, `S` × {name, origin}, a point count `P`,
//! `P` × {segment ID (`i16`), point ID (`i16`), name, flags (`u32`),
//! position}. Names are `i32`-length-prefixed UTF-8.
//!
//! Accepted forms, because the sources disagree (§4.8, §13.4): the point
//! count is read when `S == 0`, and also when `S > 0` and bytes remain
//! (a payload that ends after the segments has `P = 0`); a point with a
//! negative point ID ends the list (the Xsens sample SDK's rule) and the
//! bytes after it are ignored. Otherwise the entries must use up the payload
//! exactly. Each MVN datagram of type 13 is complete on its own (the sample
//! is split at the application level: one datagram of segments, then
//! datagrams of points), so callers merge datagrams, not bytes.

use crate::bytes::{check_finite, f32s_at, i16_at, i32_at, put, put_f32s, u32_at};
use crate::error::Error;

/// A segment origin in the null pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleSegment<'a> {
    /// Segment name.
    pub name: &'a str,
    /// Origin in global space, ideal T-pose (m).
    pub origin: [f32; 3],
}

/// A point on a segment in the null pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalePoint<'a> {
    /// Segment ID.
    pub segment: i16,
    /// Point ID (non-negative).
    pub point: i16,
    /// Point name.
    pub name: &'a str,
    /// Flags, as sent.
    pub flags: u32,
    /// Position relative to the segment origin (m).
    pub position: [f32; 3],
}

/// A validated type-13 payload, or one to emit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scaling<'a> {
    /// Parsed from the wire: entries are read lazily from the bytes.
    Parsed(ParsedScaling<'a>),
    /// Built for emitting.
    Built {
        /// The segments.
        segments: &'a [ScaleSegment<'a>],
        /// The points.
        points: &'a [ScalePoint<'a>],
    },
}

/// The checked bytes of a parsed type-13 payload.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParsedScaling<'a> {
    segment_bytes: &'a [u8],
    segments: usize,
    point_bytes: &'a [u8],
    points: usize,
}

fn string_at(b: &[u8], at: usize) -> Result<(&str, usize), Error> {
    let bad = Error::BadString { offset: at };
    let n = usize::try_from(i32_at(b, at)).map_err(|_| bad)?;
    let start = at.checked_add(4).ok_or(bad)?;
    let end = start.checked_add(n).ok_or(bad)?;
    let s = b.get(start..end).ok_or(bad)?;
    Ok((core::str::from_utf8(s).map_err(|_| bad)?, end))
}

fn count_at(b: &[u8], at: usize) -> Result<usize, Error> {
    if b.len() < at + 4 {
        return Err(Error::BadCount { offset: at });
    }
    usize::try_from(i32_at(b, at)).map_err(|_| Error::BadCount { offset: at })
}

fn floats_at(b: &[u8], at: usize) -> Result<[f32; 3], Error> {
    if b.len() < at + 12 {
        return Err(Error::BadPayloadLength { len: b.len() });
    }
    check_finite(b, at, 3).map_err(|offset| Error::NonFinite { offset })?;
    Ok(f32s_at(b, at))
}

fn segment_at(b: &[u8], at: usize) -> Result<(ScaleSegment<'_>, usize), Error> {
    let (name, at) = string_at(b, at)?;
    let origin = floats_at(b, at)?;
    Ok((ScaleSegment { name, origin }, at + 12))
}

fn point_at(b: &[u8], at: usize) -> Result<(ScalePoint<'_>, usize), Error> {
    if b.len() < at + 4 {
        return Err(Error::BadPayloadLength { len: b.len() });
    }
    let (segment, point) = (i16_at(b, at), i16_at(b, at + 2));
    let (name, at) = string_at(b, at + 4)?;
    if b.len() < at + 4 {
        return Err(Error::BadPayloadLength { len: b.len() });
    }
    let flags = u32_at(b, at);
    let position = floats_at(b, at + 4)?;
    let p = ScalePoint {
        segment,
        point,
        name,
        flags,
        position,
    };
    Ok((p, at + 16))
}

impl<'a> Scaling<'a> {
    /// Parses and checks a payload (every string, count and float).
    pub fn parse(payload: &'a [u8]) -> Result<Self, Error> {
        let segments = count_at(payload, 0)?;
        let mut at = 4;
        for _ in 0..segments {
            at = segment_at(payload, at)?.1;
        }
        let segment_bytes = payload.get(4..at).unwrap_or(&[]);
        let points = if segments == 0 || at < payload.len() {
            let n = count_at(payload, at)?;
            at += 4;
            n
        } else {
            0
        };
        let first_point = at;
        let mut kept = 0;
        for _ in 0..points {
            let (p, next) = point_at(payload, at)?;
            if p.point < 0 {
                break;
            }
            kept += 1;
            at = next;
        }
        let terminated = kept < points;
        if !terminated && at != payload.len() {
            return Err(Error::BadPayloadLength { len: payload.len() });
        }
        Ok(Scaling::Parsed(ParsedScaling {
            segment_bytes,
            segments,
            point_bytes: payload.get(first_point..at).unwrap_or(&[]),
            points: kept,
        }))
    }

    /// Number of segments.
    pub fn segment_count(&self) -> usize {
        match self {
            Scaling::Parsed(p) => p.segments,
            Scaling::Built { segments, .. } => segments.len(),
        }
    }

    /// Number of points (up to a terminating negative point ID).
    pub fn point_count(&self) -> usize {
        match self {
            Scaling::Parsed(p) => p.points,
            Scaling::Built { points, .. } => points.len(),
        }
    }

    /// Segment `i`.
    pub fn segment(&self, i: usize) -> Option<ScaleSegment<'a>> {
        match *self {
            Scaling::Parsed(p) => walk(p.segment_bytes, i, segment_at),
            Scaling::Built { segments, .. } => segments.get(i).copied(),
        }
    }

    /// Point `i`.
    pub fn point(&self, i: usize) -> Option<ScalePoint<'a>> {
        match *self {
            Scaling::Parsed(p) => walk(p.point_bytes, i, point_at),
            Scaling::Built { points, .. } => points.get(i).copied(),
        }
    }

    /// The segments, in order.
    pub fn segments(&self) -> impl Iterator<Item = ScaleSegment<'a>> + use<'a> {
        let s = *self;
        (0..s.segment_count()).filter_map(move |i| s.segment(i))
    }

    /// The points, in order.
    pub fn points(&self) -> impl Iterator<Item = ScalePoint<'a>> + use<'a> {
        let s = *self;
        (0..s.point_count()).filter_map(move |i| s.point(i))
    }

    /// Payload length this value emits.
    pub fn buffer_len(&self) -> usize {
        let segs: usize = self.segments().map(|s| 4 + s.name.len() + 12).sum();
        let pts: usize = self.points().map(|p| 8 + p.name.len() + 16).sum();
        8 + segs + pts
    }

    pub(crate) fn write(&self, b: &mut [u8]) {
        // `Message::emit` checked the total against `u16::MAX`, so every
        // count and length below fits an `i32`.
        let len = |n: usize| (n as i32).to_be_bytes();
        put(b, 0, &len(self.segment_count()));
        let mut at = 4;
        for s in self.segments() {
            put(b, at, &len(s.name.len()));
            put(b, at + 4, s.name.as_bytes());
            at += 4 + s.name.len();
            put_f32s(b, at, &s.origin);
            at += 12;
        }
        put(b, at, &len(self.point_count()));
        at += 4;
        for p in self.points() {
            put(b, at, &p.segment.to_be_bytes());
            put(b, at + 2, &p.point.to_be_bytes());
            put(b, at + 4, &len(p.name.len()));
            put(b, at + 8, p.name.as_bytes());
            at += 8 + p.name.len();
            put(b, at, &p.flags.to_be_bytes());
            put_f32s(b, at + 4, &p.position);
            at += 16;
        }
    }
}

/// The `i`-th entry of checked bytes, walking from the start.
fn walk<'a, E>(
    b: &'a [u8],
    i: usize,
    entry: impl Fn(&'a [u8], usize) -> Result<(E, usize), Error>,
) -> Option<E> {
    let mut at = 0;
    for _ in 0..i {
        at = entry(b, at).ok()?.1;
    }
    entry(b, at).ok().map(|(e, _)| e)
}
