//! The CDR envelope of a ROS 2 message: the 4-byte encapsulation header, then the body.
//! Bodies are (de)serialized with `cdr-encoding`; alignment counts from the end of the header.

use crate::bag::error::{DecodeError, EncodeError};
use byteorder::{BigEndian, ByteOrder, LittleEndian};
use serde::{Deserialize, Serialize};

/// Little-endian plain CDR, what every ROS 2 middleware writes on common hardware.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Big-endian plain CDR.
pub const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Decodes a whole CDR payload (header included) into `T`, borrowing from `payload`.
pub fn decode<'a, T: Deserialize<'a>>(payload: &'a [u8]) -> Result<T, DecodeError> {
    if payload.len() < 4 {
        return Err(DecodeError::NoHeader(payload.len()));
    }
    let (header, body) = payload.split_at(4);
    let decoded = match (header[0], header[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        (0x00, 0x00) => cdr_encoding::from_bytes::<T, BigEndian>(body),
        (a, b) => return Err(DecodeError::Encapsulation(a, b)),
    };
    decoded
        .map(|(value, _consumed)| value)
        .map_err(|e| DecodeError::Cdr(e.to_string()))
}

/// Encodes `value` as little-endian CDR with its encapsulation header.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, EncodeError> {
    encode_with::<T, LittleEndian>(value, CDR_LE)
}

/// Encodes `value` as big-endian CDR; used by tests to prove the reader honours the header.
pub fn encode_big_endian<T: Serialize>(value: &T) -> Result<Vec<u8>, EncodeError> {
    encode_with::<T, BigEndian>(value, CDR_BE)
}

fn encode_with<T: Serialize, BO: ByteOrder>(
    value: &T,
    header: [u8; 4],
) -> Result<Vec<u8>, EncodeError> {
    let mut out = header.to_vec();
    let body = cdr_encoding::to_vec::<T, BO>(value).map_err(|e| EncodeError(e.to_string()))?;
    out.extend_from_slice(&body);
    Ok(out)
}

/// Serde adapter for fixed `float64[N]` arrays longer than serde's built-in 32.
pub mod fixed_array {
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::ser::SerializeTuple;
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer, const N: usize>(
        value: &[f64; N],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        let mut tuple = serializer.serialize_tuple(N)?;
        for v in value {
            tuple.serialize_element(v)?;
        }
        tuple.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        deserializer: D,
    ) -> Result<[f64; N], D::Error> {
        struct ArrayVisitor<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for ArrayVisitor<N> {
            type Value = [f64; N];
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "an array of {N} float64")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = [0.0; N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(out)
            }
        }
        deserializer.deserialize_tuple(N, ArrayVisitor::<N>)
    }
}
