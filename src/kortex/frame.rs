//! TCP framing of the Kortex protocol (docs/gen3.md §3): an 8-byte magic, a 4-byte big-endian
//! length, then one serialized [`Frame`]. The header's four fixed32 words pack bit fields;
//! [`HeaderFields`] is their typed form.

use super::messages::{Frame, Header};
use prost::Message;

/// Every frame on the TCP stream starts with these bytes ("\x07xEtRoK\x07").
pub const MAGIC: [u8; 8] = [0x07, 0x78, 0x45, 0x74, 0x52, 0x6F, 0x4B, 0x07];
/// Magic plus the big-endian length word.
pub const PREFIX_LEN: usize = 12;
/// The largest frame body either side accepts: anything longer is a broken or hostile peer,
/// and refusing it bounds what one connection can make us allocate.
pub const MAX_FRAME_LEN: usize = 1 << 20;

/// What a frame carries (`frame_info` bits 27:24).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameType {
    Request,
    Raw,
    Response,
    Notification,
    Ping,
    Pong,
    /// A value this side does not know; kept so that decoding a header never fails.
    Unknown(u8),
}

impl FrameType {
    pub const fn code(self) -> u8 {
        match self {
            FrameType::Request => 1,
            FrameType::Raw => 2,
            FrameType::Response => 3,
            FrameType::Notification => 5,
            FrameType::Ping => 7,
            FrameType::Pong => 8,
            FrameType::Unknown(c) => c,
        }
    }

    pub const fn from_code(code: u8) -> FrameType {
        match code {
            1 => FrameType::Request,
            2 => FrameType::Raw,
            3 => FrameType::Response,
            5 => FrameType::Notification,
            7 => FrameType::Ping,
            8 => FrameType::Pong,
            c => FrameType::Unknown(c),
        }
    }
}

/// The header version and service version this side speaks.
pub const HEADER_VERSION: u8 = 1;
pub const SERVICE_VERSION: u8 = 1;

/// The bit fields of a [`Header`], unpacked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeaderFields {
    /// `frame_info` 31:28.
    pub header_version: u8,
    /// `frame_info` 27:24.
    pub frame_type: FrameType,
    /// `frame_info` 23:16; 0 is the base.
    pub device_id: u8,
    /// `frame_info` 15:12; non-zero means the payload is an `Error`.
    pub error_code: u8,
    /// `frame_info` 11:0.
    pub error_sub_code: u16,
    /// `message_info` 31:16.
    pub session_id: u16,
    /// `message_info` 15:0; for a notification, the subscription handle.
    pub message_id: u16,
    /// `service_info` 31:28.
    pub service_version: u8,
    /// `service_info` 27:0: `(service id << 16) | rpc id`.
    pub function_uid: u32,
    /// `payload_info` 23:0.
    pub payload_len: u32,
}

impl HeaderFields {
    /// A header with the versions this side speaks and everything else zero.
    pub const fn new(frame_type: FrameType, function_uid: u32) -> HeaderFields {
        HeaderFields {
            header_version: HEADER_VERSION,
            frame_type,
            device_id: 0,
            error_code: 0,
            error_sub_code: 0,
            session_id: 0,
            message_id: 0,
            service_version: SERVICE_VERSION,
            function_uid,
            payload_len: 0,
        }
    }

    /// The service id (`function_uid` bits 27:16).
    pub const fn service_id(&self) -> u32 {
        self.function_uid >> 16
    }

    /// Packs the fields; values wider than their field are truncated to it.
    pub fn to_header(&self) -> Header {
        Header {
            frame_info: (u32::from(self.header_version & 0xF) << 28)
                | (u32::from(self.frame_type.code() & 0xF) << 24)
                | (u32::from(self.device_id) << 16)
                | (u32::from(self.error_code & 0xF) << 12)
                | u32::from(self.error_sub_code & 0xFFF),
            message_info: (u32::from(self.session_id) << 16) | u32::from(self.message_id),
            service_info: (u32::from(self.service_version & 0xF) << 28)
                | (self.function_uid & 0x0FFF_FFFF),
            payload_info: self.payload_len & 0x00FF_FFFF,
        }
    }

    #[allow(clippy::cast_possible_truncation)] // each field is masked to its width first
    pub fn from_header(h: &Header) -> HeaderFields {
        HeaderFields {
            header_version: (h.frame_info >> 28) as u8,
            frame_type: FrameType::from_code(((h.frame_info >> 24) & 0xF) as u8),
            device_id: ((h.frame_info >> 16) & 0xFF) as u8,
            error_code: ((h.frame_info >> 12) & 0xF) as u8,
            error_sub_code: (h.frame_info & 0xFFF) as u16,
            session_id: (h.message_info >> 16) as u16,
            message_id: (h.message_info & 0xFFFF) as u16,
            service_version: (h.service_info >> 28) as u8,
            function_uid: h.service_info & 0x0FFF_FFFF,
            payload_len: h.payload_info & 0x00FF_FFFF,
        }
    }
}

/// A frame with its header unpacked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Packet {
    pub header: HeaderFields,
    pub payload: Vec<u8>,
}

impl Packet {
    /// A packet whose `payload_len` matches `payload`.
    pub fn new(mut header: HeaderFields, payload: Vec<u8>) -> Packet {
        #[allow(clippy::cast_possible_truncation)] // frames are capped far below 2^24
        {
            header.payload_len = payload.len() as u32;
        }
        Packet { header, payload }
    }

    /// The serialized `Frame` alone: one UDP datagram, or the body of a TCP frame.
    pub fn encode_frame(&self) -> Vec<u8> {
        self.to_frame().encode_to_vec()
    }

    /// The packet on the TCP stream: magic, big-endian length, serialized `Frame`.
    pub fn encode(&self) -> Vec<u8> {
        let frame = self.to_frame();
        let len = frame.encoded_len();
        let mut out = Vec::with_capacity(PREFIX_LEN + len);
        out.extend_from_slice(&MAGIC);
        #[allow(clippy::cast_possible_truncation)] // a frame never approaches 4 GiB
        out.extend_from_slice(&(len as u32).to_be_bytes());
        frame.encode(&mut out).expect("a Vec grows as needed");
        out
    }

    /// Decodes one serialized `Frame` (a UDP datagram, or a TCP frame's body). A missing header
    /// or header word reads as 0, as proto3 says.
    pub fn decode_frame(bytes: &[u8]) -> Result<Packet, prost::DecodeError> {
        Frame::decode(bytes).map(Packet::from_frame)
    }

    fn to_frame(&self) -> Frame {
        Frame {
            header: Some(self.header.to_header()),
            payload: self.payload.clone(),
        }
    }

    fn from_frame(frame: Frame) -> Packet {
        Packet {
            header: HeaderFields::from_header(&frame.header.unwrap_or_default()),
            payload: frame.payload,
        }
    }
}

/// The stream is out of step; the decoder has dropped its buffer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    #[error("bad frame magic {0:02x?}: the stream is out of step")]
    BadMagic([u8; 8]),
    #[error("a frame of {0} bytes exceeds the {MAX_FRAME_LEN}-byte limit")]
    TooLong(u32),
}

/// A streaming decoder: feed it bytes as they arrive, it hands back whole frames. Its buffer
/// never holds more than one frame, so it never grows past `PREFIX_LEN + MAX_FRAME_LEN`.
#[derive(Debug, Default)]
pub struct FrameDecoder {
    buf: Vec<u8>,
    /// The body length once the prefix has been read.
    body_len: Option<usize>,
}

impl FrameDecoder {
    pub fn new() -> FrameDecoder {
        FrameDecoder::default()
    }

    /// Bytes held for a frame not yet complete.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// The buffer's allocation, for tests of the memory bound.
    pub fn capacity(&self) -> usize {
        self.buf.capacity()
    }

    /// Consumes `input`, calling `on_frame` for each complete frame (a frame whose protobuf does
    /// not decode is reported as `Err` and skipped: the stream stays in step). A bad magic or an
    /// oversized length drops the buffer and the rest of `input`, and returns the error.
    pub fn feed(
        &mut self,
        mut input: &[u8],
        mut on_frame: impl FnMut(Result<Packet, prost::DecodeError>),
    ) -> Result<(), FrameError> {
        while !input.is_empty() {
            let want = match self.body_len {
                None => PREFIX_LEN,
                Some(len) => PREFIX_LEN + len,
            };
            let take = (want - self.buf.len()).min(input.len());
            if self.body_len.is_none() {
                // Check the magic as early as possible so garbage is never buffered.
                let start = self.buf.len();
                let magic_end = (start + take).min(MAGIC.len());
                if start < magic_end && input[..magic_end - start] != MAGIC[start..magic_end] {
                    let mut seen = [0u8; 8];
                    seen[..start].copy_from_slice(&self.buf[..start]);
                    seen[start..magic_end].copy_from_slice(&input[..magic_end - start]);
                    self.reset();
                    return Err(FrameError::BadMagic(seen));
                }
            }
            self.buf.extend_from_slice(&input[..take]);
            input = &input[take..];
            if self.buf.len() < want {
                break;
            }
            match self.body_len {
                None => {
                    let len =
                        u32::from_be_bytes([self.buf[8], self.buf[9], self.buf[10], self.buf[11]]);
                    let len_usize = usize::try_from(len).unwrap_or(usize::MAX);
                    if len_usize > MAX_FRAME_LEN {
                        self.reset();
                        return Err(FrameError::TooLong(len));
                    }
                    self.buf.reserve_exact(len_usize);
                    self.body_len = Some(len_usize);
                    if len_usize == 0 {
                        self.finish(&mut on_frame);
                    }
                }
                Some(_) => self.finish(&mut on_frame),
            }
        }
        Ok(())
    }

    fn finish(&mut self, on_frame: &mut impl FnMut(Result<Packet, prost::DecodeError>)) {
        let decoded = Packet::decode_frame(&self.buf[PREFIX_LEN..]);
        self.buf.clear();
        self.body_len = None;
        if self.buf.capacity() > 4096 {
            self.buf.shrink_to(4096);
        }
        on_frame(decoded);
    }

    /// Forgets everything buffered: the next byte must start a frame.
    pub fn reset(&mut self) {
        self.buf = Vec::new();
        self.body_len = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packet() -> Packet {
        let mut h = HeaderFields::new(FrameType::Response, 0x2007e);
        h.session_id = 7;
        h.message_id = 65535;
        h.error_code = 3;
        h.error_sub_code = 0xABC;
        Packet::new(h, vec![1, 2, 3])
    }

    #[test]
    fn header_fields_round_trip() {
        let p = packet();
        assert_eq!(HeaderFields::from_header(&p.header.to_header()), p.header);
        assert_eq!(p.header.to_header().message_info, 0x0007_FFFF);
        assert_eq!(p.header.to_header().frame_info, 0x1300_3ABC);
    }

    #[test]
    fn decodes_byte_by_byte_and_in_bulk() {
        let bytes = [packet().encode(), packet().encode()].concat();
        let mut d = FrameDecoder::new();
        let mut got = Vec::new();
        for b in &bytes {
            d.feed(std::slice::from_ref(b), |f| got.push(f)).unwrap();
        }
        d.feed(&bytes, |f| got.push(f)).unwrap();
        assert_eq!(got.len(), 4);
        assert!(got.iter().all(|f| f.as_ref().ok() == Some(&packet())));
        assert_eq!(d.buffered(), 0);
    }

    #[test]
    fn bad_magic_drops_the_buffer() {
        let mut d = FrameDecoder::new();
        let good = packet().encode();
        d.feed(&good[..5], |_| panic!("no frame yet")).unwrap();
        let err = d.feed(b"xyz", |_| panic!("no frame")).unwrap_err();
        assert!(matches!(err, FrameError::BadMagic(_)));
        assert_eq!(d.buffered(), 0);
        let mut n = 0;
        d.feed(&good, |_| n += 1).unwrap();
        assert_eq!(n, 1);
    }

    #[test]
    fn refuses_oversized_frames_before_allocating() {
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&(MAX_FRAME_LEN as u32 + 1).to_be_bytes());
        let mut d = FrameDecoder::new();
        assert_eq!(
            d.feed(&bytes, |_| ()),
            Err(FrameError::TooLong(MAX_FRAME_LEN as u32 + 1))
        );
        assert!(d.capacity() < 64);
    }
}
