"""Transports: move whole frames between host and robot, over UDP or a serial line.

One small interface, :class:`Transport` (``send(frame)``, ``recv(timeout_s)``, ``close()``),
opened from a URL by :func:`open_transport`:

- ``udp://HOST:PORT`` (the default): one datagram per frame. As a client the socket is
  connected to the robot, so the kernel drops datagrams from any other address; with
  ``listen=True`` it is bound to ``HOST:PORT`` (port 0 picks a free one, see
  :attr:`UdpTransport.local_url`), reports the sender of each datagram
  (:attr:`Transport.last_sender`) and sends to the address it is given: which sender is the
  peer is the session's decision (:mod:`pmrl.hardware.session`), not the socket's.
- ``serial:///dev/ttyUSB0?baud=2000000`` (pyserial, ``pip install pmrl[hardware]``): a byte
  stream, so frames are COBS-encoded and each is followed by one zero byte (see :mod:`.cobs` and
  ``docs/protocol.md``). pyserial's own URLs work after ``serial:``, e.g. ``serial:loop://``.
"""

from __future__ import annotations

import abc
import ipaddress
import select
import socket
import urllib.parse
from typing import Any

from pmrl.hardware import cobs

UDP_RECEIVE_BYTES = 2048
"""Receive buffer per datagram: larger than any valid frame, so oversized ones are seen whole
(and rejected) instead of being cut to a plausible length."""

Address = tuple[str, int]
"""A UDP address, ``(host, port)``."""

DEFAULT_BAUD = 2_000_000
"""Serial line rate: one SENSOR frame (170 bytes, 186 with a MAC, + 3 of COBS and delimiter) per
ms needs 1.73 (1.89) Mbaud with 8N1."""


class Transport(abc.ABC):
    """Sends and receives whole frames (bytes), one at a time."""

    @abc.abstractmethod
    def send(self, frame: bytes, to: Address | None = None) -> None:
        """Sends one frame; a listening socket sends it ``to`` that address, and drops it
        without one. (A point-to-point link has one peer and ignores ``to``.)"""

    @abc.abstractmethod
    def recv(self, timeout_s: float) -> bytes | None:
        """The next received frame, waiting at most ``timeout_s`` (0: poll), or None."""

    @abc.abstractmethod
    def close(self) -> None:
        """Releases the socket or port; further calls fail."""

    @property
    def last_sender(self) -> Address | None:
        """Where the last received frame came from: ``(host, port)`` on a listening socket,
        None on a point-to-point link (a serial line, a connected client)."""
        return None

    def __enter__(self) -> Transport:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class UdpTransport(Transport):
    """Frames as UDP datagrams; see the module docstring for client and listening modes."""

    def __init__(self, host: str, port: int, *, listen: bool = False) -> None:
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._last_sender: Address | None = None
        self._listen = listen
        try:
            if listen:
                self._socket.bind((host, port))
            else:
                self._socket.connect((host, port))
        except OSError:
            self._socket.close()
            raise
        self._socket.setblocking(False)

    @property
    def local_url(self) -> str:
        """``udp://HOST:PORT`` of the bound local address (the actual port when 0 was asked)."""
        host, port = self._socket.getsockname()[:2]
        return f"udp://{host}:{port}"

    @property
    def last_sender(self) -> Address | None:
        return self._last_sender if self._listen else None

    def send(self, frame: bytes, to: Address | None = None) -> None:
        try:
            if not self._listen:
                self._socket.send(frame)
            elif to is not None:
                self._socket.sendto(frame, to)
        except (BlockingIOError, ConnectionRefusedError):
            # UDP gives no delivery promise: a full buffer or an ICMP "port unreachable" from an
            # earlier datagram is a lost frame, which the watchdogs on both sides handle.
            pass

    def recv(self, timeout_s: float) -> bytes | None:
        while True:
            try:
                data, sender = self._socket.recvfrom(UDP_RECEIVE_BYTES)
            except BlockingIOError:
                if timeout_s <= 0:
                    return None
                ready, _, _ = select.select([self._socket], [], [], timeout_s)
                if not ready:
                    return None
                timeout_s = 0.0
                continue
            except ConnectionRefusedError:
                continue
            self._last_sender = sender
            return data

    def close(self) -> None:
        self._socket.close()


class SerialTransport(Transport):
    """COBS-framed frames over a serial port (pyserial)."""

    def __init__(self, port: str, baud: int = DEFAULT_BAUD) -> None:
        try:
            import serial  # type: ignore[import-untyped]
        except ImportError:
            raise ImportError(
                "serial transport needs pyserial: pip install 'pmrl[hardware]'"
            ) from None
        self._port: Any = serial.serial_for_url(port, baudrate=baud, timeout=0)
        self._buffer = bytearray()
        self.framing_errors = 0
        """Chunks between delimiters that were not valid COBS (line noise), dropped."""

    def send(self, frame: bytes, to: Address | None = None) -> None:
        self._port.write(cobs.encode(frame) + b"\x00")

    def recv(self, timeout_s: float) -> bytes | None:
        self._port.timeout = 0
        while True:
            frame = self._next_buffered()
            if frame is not None:
                return frame
            waiting = self._port.in_waiting
            if waiting:
                self._buffer += self._port.read(waiting)
                continue
            if timeout_s <= 0:
                return None
            self._port.timeout = timeout_s
            chunk = self._port.read(1)
            self._port.timeout = 0
            if not chunk:
                return None
            self._buffer += chunk
            timeout_s = 0.0

    def _next_buffered(self) -> bytes | None:
        while True:
            end = self._buffer.find(0)
            if end < 0:
                return None
            chunk = bytes(self._buffer[:end])
            del self._buffer[: end + 1]
            if not chunk:
                continue
            try:
                return cobs.decode(chunk)
            except ValueError:
                self.framing_errors += 1

    def close(self) -> None:
        self._port.close()


def parse_url(url: str) -> tuple[str, dict[str, Any]]:
    """``(scheme, arguments)`` of a transport URL, the arguments for the transport's class.

    >>> parse_url("udp://127.0.0.1:9000")
    ('udp', {'host': '127.0.0.1', 'port': 9000})
    >>> parse_url("serial:///dev/ttyACM0?baud=1000000")
    ('serial', {'port': '/dev/ttyACM0', 'baud': 1000000})
    """
    if not isinstance(url, str):
        raise TypeError(f"url = {url!r}: expected a string such as 'udp://127.0.0.1:9000'")
    scheme, _, rest = url.partition(":")
    if scheme == "udp":
        parts = urllib.parse.urlsplit(url)
        try:
            port = parts.port
        except ValueError:
            port = None
        if not parts.hostname or port is None or parts.path not in ("", "/") or parts.query:
            raise ValueError(f"url = {url!r}: expected udp://HOST:PORT with a port in [0, 65535]")
        return "udp", {"host": parts.hostname, "port": port}
    if scheme == "serial":
        path, _, query = rest.partition("?")
        device = path[2:] if path.startswith("//") else path
        try:
            options = urllib.parse.parse_qs(query, strict_parsing=bool(query))
        except ValueError:
            raise ValueError(f"url = {url!r}: expected options as ?baud=N") from None
        unknown = sorted(set(options) - {"baud"})
        if not device or unknown:
            raise ValueError(
                f"url = {url!r}: expected serial://PORT[?baud=N] (unknown options {unknown})"
            )
        baud = DEFAULT_BAUD
        if "baud" in options:
            text = options["baud"][-1]
            if not text.isdigit() or int(text) <= 0:
                raise ValueError(f"url = {url!r}: baud = {text!r}, expected a positive integer")
            baud = int(text)
        return "serial", {"port": device, "baud": baud}
    raise ValueError(f"url = {url!r}: expected a udp:// or serial:// URL")


def open_transport(url: str, *, listen: bool = False) -> Transport:
    """The transport for ``url`` (see :func:`parse_url`); ``listen`` binds a UDP server."""
    scheme, arguments = parse_url(url)
    if scheme == "udp":
        return UdpTransport(arguments["host"], arguments["port"], listen=listen)
    return SerialTransport(arguments["port"], arguments["baud"])


def listens_beyond_this_machine(url: str) -> bool:
    """Whether a listener on ``url`` can be reached from other machines: a ``udp://`` URL whose
    host is not a loopback address (127.0.0.0/8, ::1, ``localhost``). A serial port cannot."""
    scheme, arguments = parse_url(url)
    if scheme != "udp":
        return False
    host = arguments["host"]
    if host == "localhost":
        return False
    try:
        return not ipaddress.ip_address(host).is_loopback
    except ValueError:
        return True
