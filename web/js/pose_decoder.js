// Decoder of the binary pose layout MPOS (docs/outputs.md#binary-poses-mpos), the poses of
// `/ws?encoding=binary`: one ArrayBuffer in, the same object as a JSON pose message out, so the
// rest of the page cannot tell the encodings apart. Pure functions.

const MPOS_MAGIC = 0x534f504d; // "MPOS" read as a little-endian u32
const MPOS_VERSION = 1;
const MPOS_HEADER_BYTES = 36;
const MPOS_BONE_BYTES = 16;

// {type: 'pose', seq, t, root: [x, y, z], q: {bone: [x, y, z, w]}}, bones named in the order of
// the skeleton message; null when the buffer is not an MPOS version 1 pose of that skeleton.
export function decode_mpos(buffer, bone_names) {
  if (!(buffer instanceof ArrayBuffer) || buffer.byteLength < MPOS_HEADER_BYTES) return null;
  const v = new DataView(buffer);
  if (v.getUint32(0, true) !== MPOS_MAGIC || v.getUint16(4, true) !== MPOS_VERSION) return null;
  const n = v.getUint16(6, true);
  if (buffer.byteLength !== MPOS_HEADER_BYTES + MPOS_BONE_BYTES * n || n > bone_names.length) return null;
  const q = {};
  for (let i = 0; i < n; i++) {
    const o = MPOS_HEADER_BYTES + MPOS_BONE_BYTES * i;
    q[bone_names[i]] = [v.getFloat32(o, true), v.getFloat32(o + 4, true), v.getFloat32(o + 8, true),
      v.getFloat32(o + 12, true)];
  }
  return {
    type: 'pose',
    seq: Number(v.getBigUint64(8, true)),
    t: v.getFloat64(16, true),
    root: [v.getFloat32(24, true), v.getFloat32(28, true), v.getFloat32(32, true)],
    q,
  };
}

// The pose encoding the page asks for: `?encoding=binary` in its own address, else JSON.
export function requested_encoding(search = location.search) {
  return new URLSearchParams(search).get('encoding') === 'binary' ? 'binary' : 'json';
}
