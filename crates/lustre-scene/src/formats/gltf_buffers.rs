//! The buffers of a glTF file: where each one's bytes come from (for messages that give a
//! byte offset in the file), the GLB binary chunk's position, and base64 `data:` URIs.

pub(super) enum BufferOrigin {
    /// The GLB's binary chunk, whose data starts at this byte of the file.
    Glb(usize),
    Uri(String),
}

impl BufferOrigin {
    pub(super) fn describe(&self) -> String {
        match self {
            BufferOrigin::Glb(_) => "the GLB's binary chunk".to_string(),
            BufferOrigin::Uri(u) => u.clone(),
        }
    }

    /// Where byte `at` of the buffer is, for a message.
    pub(super) fn at(&self, at: usize) -> String {
        match self {
            BufferOrigin::Glb(start) => format!(
                "byte {} of the file (byte {at} of its binary chunk)",
                start + at
            ),
            BufferOrigin::Uri(u) => format!("byte {at} of {u}"),
        }
    }
}

/// Where a GLB's binary chunk data starts: after the 12-byte header, the JSON chunk (8-byte
/// chunk header + its length) and the binary chunk's own 8-byte header.
pub(super) fn glb_bin_offset(bytes: &[u8]) -> usize {
    if bytes.len() >= 16 && bytes.starts_with(b"glTF") {
        let json_len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        20 + json_len + 8
    } else {
        0
    }
}

/// `data:[<mime>][;base64],<data>`: base64 only (glTF buffers are binary).
pub(super) fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let (head, data) = rest
        .split_once(',')
        .ok_or("a data URI without a ',' before its data")?;
    if !head.ends_with(";base64") {
        return Err("a data URI that is not base64".into());
    }
    let mut out = Vec::with_capacity(data.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0;
    for (i, c) in data.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            _ => {
                return Err(format!(
                    "character {} of the base64 data is not base64",
                    i + 1
                ))
            }
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}
