//! LZF (liblzf) compression, as used by PCD `DATA binary_compressed`.
//!
//! The stream is a sequence of runs: a control byte below 32 starts
//! `ctrl + 1` literal bytes; otherwise its top three bits give a match length
//! `len` (7 means one more length byte follows), and the low five bits with
//! the next byte an offset back into the output, from which `len + 2` bytes
//! are copied (possibly overlapping). The compressor here is the classic
//! greedy one: a hash table of 3-byte prefixes, matches up to 264 bytes
//! within an 8 KiB window.

/// Largest number of output bytes one input byte can produce (a 3-byte
/// reference yields 264 bytes); used to bound declared sizes.
pub(crate) const MAX_RATIO: usize = 88;

const MAX_LIT: usize = 32;
const MAX_OFF: usize = 1 << 13;
const MAX_REF: usize = (1 << 8) + (1 << 3);
const HASH_BITS: u32 = 14;

/// Decompresses `input` into exactly `expected` bytes, or says what is wrong.
pub(crate) fn decompress(input: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(expected);
    let mut ip = 0;
    while ip < input.len() {
        let ctrl = input[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let lit = input.get(ip..ip + len).ok_or("LZF literal run runs past the end of the data")?;
            if out.len() + len > expected {
                return Err(format!("LZF data decompresses to more than the declared {expected} bytes"));
            }
            out.extend_from_slice(lit);
            ip += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(ip).ok_or("LZF back-reference is truncated")? as usize;
                ip += 1;
            }
            let low = *input.get(ip).ok_or("LZF back-reference is truncated")? as usize;
            ip += 1;
            let back = ((ctrl & 0x1f) << 8) + low + 1;
            let len = len + 2;
            if back > out.len() {
                return Err(format!(
                    "LZF back-reference points {back} bytes back, before the start of the data"
                ));
            }
            if out.len() + len > expected {
                return Err(format!("LZF data decompresses to more than the declared {expected} bytes"));
            }
            let start = out.len() - back;
            for k in 0..len {
                let b = out[start + k];
                out.push(b);
            }
        }
    }
    if out.len() != expected {
        return Err(format!("LZF data decompresses to {} bytes, not the declared {expected}", out.len()));
    }
    Ok(out)
}

fn hash(b: &[u8]) -> usize {
    let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
    (v.wrapping_mul(2654435761) >> (32 - HASH_BITS)) as usize
}

/// Compresses `input` (never fails; incompressible data grows by 1/32).
pub(crate) fn compress(input: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(input.len() + input.len() / MAX_LIT + 1);
    let mut table = vec![usize::MAX; 1 << HASH_BITS];
    let mut ctrl_pos = out.len();
    out.push(0);
    let mut lit = 0usize;
    let mut ip = 0;
    while ip < input.len() {
        if ip + 2 < input.len() {
            let h = hash(&input[ip..]);
            let candidate = table[h];
            table[h] = ip;
            if candidate != usize::MAX
                && ip - candidate <= MAX_OFF
                && input[candidate..candidate + 3] == input[ip..ip + 3]
            {
                let max = MAX_REF.min(input.len() - ip);
                let mut len = 3;
                while len < max && input[candidate + len] == input[ip + len] {
                    len += 1;
                }
                if lit > 0 {
                    out[ctrl_pos] = (lit - 1) as u8;
                } else {
                    out.pop();
                }
                let off = ip - candidate - 1;
                let code = len - 2;
                if code < 7 {
                    out.push(((off >> 8) + (code << 5)) as u8);
                } else {
                    out.push(((off >> 8) + (7 << 5)) as u8);
                    out.push((code - 7) as u8);
                }
                out.push((off & 0xff) as u8);
                ip += len;
                ctrl_pos = out.len();
                out.push(0);
                lit = 0;
                continue;
            }
        }
        out.push(input[ip]);
        ip += 1;
        lit += 1;
        if lit == MAX_LIT {
            out[ctrl_pos] = (MAX_LIT - 1) as u8;
            ctrl_pos = out.len();
            out.push(0);
            lit = 0;
        }
    }
    if lit > 0 {
        out[ctrl_pos] = (lit - 1) as u8;
    } else {
        out.pop();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_compresses_repetitive_data() {
        let mut data: Vec<u8> = (0..5000u32).flat_map(|i| ((i % 97) as f32).to_le_bytes()).collect();
        data.extend(std::iter::repeat_n(7u8, 3000));
        data.extend((0..300u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8));
        let packed = compress(&data);
        assert!(packed.len() < data.len() / 3, "{} vs {}", packed.len(), data.len());
        assert_eq!(decompress(&packed, data.len()).unwrap(), data);
        for n in [0, 1, 2, 3, 31, 32, 33] {
            let d: Vec<u8> = (0..n as u8).collect();
            assert_eq!(decompress(&compress(&d), d.len()).unwrap(), d);
        }
    }

    #[test]
    fn known_stream_decodes() {
        // "abc" literal, then a back-reference of 6 bytes at distance 3: "abcabcabc".
        let stream = [2, b'a', b'b', b'c', (4 << 5), 2];
        assert_eq!(decompress(&stream, 9).unwrap(), b"abcabcabc");
    }

    #[test]
    fn corrupt_streams_are_errors() {
        assert!(decompress(&[5, 1, 2], 6).unwrap_err().contains("past the end"));
        assert!(decompress(&[0, 1, 0x20, 9], 4).unwrap_err().contains("before the start"));
        assert!(decompress(&[0, 1], 3).unwrap_err().contains("not the declared"));
        assert!(decompress(&[1, 1, 2], 1).unwrap_err().contains("more than"));
    }
}
