"""Consistent Overhead Byte Stuffing (Cheshire and Baker, 1999): framing for the serial link.

COBS rewrites a frame so that it contains no zero byte, at a cost of one byte per 254 (so at
most 2 bytes for any frame of this protocol); a zero byte then marks the end of each frame on the
stream. A receiver that starts mid-stream or loses bytes resynchronises at the next zero.
"""

from __future__ import annotations


def encode(data: bytes) -> bytes:
    """``data`` with its zero bytes stuffed away (the delimiter is not appended)."""
    out = bytearray()
    block = bytearray()
    last = len(data) - 1
    for index, byte in enumerate(data):
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
            continue
        block.append(byte)
        if len(block) == 254:
            out.append(255)
            out += block
            block.clear()
            if index == last:
                # A full block that ends the data needs no empty block after it (canonical COBS).
                return bytes(out)
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def decode(data: bytes) -> bytes:
    """The original bytes of a COBS block (without its delimiter); ValueError if malformed."""
    out = bytearray()
    index = 0
    size = len(data)
    while index < size:
        code = data[index]
        if code == 0:
            raise ValueError(f"zero byte at offset {index} inside a COBS block")
        end = index + code
        if end > size:
            raise ValueError(f"COBS code {code} at offset {index} runs past the block's end")
        block = data[index + 1 : end]
        if 0 in block:
            raise ValueError(f"zero byte inside the COBS block at offset {index}")
        out += block
        index = end
        if code != 255 and index < size:
            out.append(0)
    return bytes(out)
