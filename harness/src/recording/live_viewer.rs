//! A running rerun viewer that fold recordings are streamed to as they are written (`fold
//! --connect [URL]`, `fold --spawn`), besides the `.rrd` files.
//!
//! rerun's gRPC client retries its connection without end and, once its queue of 100 messages is
//! full, blocks the thread that logs: with no viewer at the address, the first attempt would
//! stall. [`LiveViewer::connect`] therefore checks the address before any attempt starts. It opens
//! a TCP connection and speaks the first step of HTTP/2, which gRPC runs over: the client's
//! connection preface and an empty SETTINGS frame (RFC 9113 §3.4). Every HTTP/2 server answers
//! with a SETTINGS frame as its first frame. A closed port, a server that stays silent and one
//! that answers in another protocol each get an error naming the address; a `rerun+https` address
//! (TLS) is checked for a listener only. Cost: one TCP round trip, at most [`ANSWER_TIMEOUT`].

use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::str::FromStr;
use std::time::Duration;

use rerun::external::re_uri::{ProxyUri, RedapUri, Scheme};

use super::DEFAULT_VIEWER_URL;
use crate::error::{Error, Result};

/// How long the check waits for the TCP connection, and then for the server's answer.
pub const ANSWER_TIMEOUT: Duration = Duration::from_secs(3);

/// The client connection preface of HTTP/2 (RFC 9113 §3.4).
const HTTP2_PREFACE: &[u8; 24] = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n";
/// An empty SETTINGS frame: length 0, type 0x4, no flags, stream 0 (RFC 9113 §6.5).
const EMPTY_SETTINGS_FRAME: [u8; 9] = [0, 0, 0, 0x4, 0, 0, 0, 0, 0];
/// The frame type of SETTINGS.
const SETTINGS: u8 = 0x4;

/// A viewer address that answered the check: recordings can be streamed to it.
#[derive(Debug, Clone)]
pub struct LiveViewer {
    url: String,
    uri: ProxyUri,
}

impl LiveViewer {
    /// The viewer at `url` (`rerun+http://HOST:PORT/proxy`), once it answers the check.
    pub fn connect(url: &str) -> Result<Self> {
        let refused = |reason: String| Error::LiveViewer {
            url: url.to_owned(),
            reason,
        };
        let RedapUri::Proxy(uri) = RedapUri::from_str(url).map_err(|e| {
            refused(format!(
                "not a rerun address ({e}); expected e.g. {}",
                DEFAULT_VIEWER_URL
            ))
        })?
        else {
            return Err(refused(format!(
                "not the address of a viewer's gRPC proxy; expected e.g. {}",
                DEFAULT_VIEWER_URL
            )));
        };
        let origin = &uri.origin;
        let address = format!("{}:{}", origin.format_host(), origin.port);
        let stream = open(&address).map_err(&refused)?;
        if origin.scheme == Scheme::RerunHttp {
            answers_http2(stream).map_err(&refused)?;
        }
        Ok(Self {
            url: url.to_owned(),
            uri,
        })
    }

    /// Starts rerun's viewer from the `rerun` executable on `PATH` (rerun's own spawn: when a
    /// viewer already listens on the default port, that one is used) and connects to it.
    pub fn spawn() -> Result<Self> {
        let options = rerun::SpawnOptions::default();
        rerun::spawn(&options).map_err(|e| Error::LiveViewer {
            url: DEFAULT_VIEWER_URL.to_owned(),
            reason: format!("could not start a viewer: {e}"),
        })?;
        Self::connect(&format!("rerun+http://127.0.0.1:{}/proxy", options.port))
    }

    /// The address, as given.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// A stream of the recording `recording_id` to this viewer.
    pub(super) fn stream(&self, recording_id: &str) -> Result<rerun::RecordingStream> {
        rerun::RecordingStreamBuilder::new("foldbench")
            .recording_id(recording_id)
            .connect_grpc_opts(self.uri.to_string())
            .map_err(|e| Error::LiveViewer {
                url: self.url.clone(),
                reason: e.to_string(),
            })
    }
}

/// A TCP connection to the first of `address`'s socket addresses that accepts one.
fn open(address: &str) -> std::result::Result<TcpStream, String> {
    let candidates = address
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {address}: {e}"))?;
    let mut last_error = None;
    for candidate in candidates {
        match TcpStream::connect_timeout(&candidate, ANSWER_TIMEOUT) {
            Ok(stream) => return Ok(stream),
            Err(e) => last_error = Some(e),
        }
    }
    Err(match last_error {
        Some(e) => format!("nothing is listening at {address} ({e}); start a viewer with `rerun`"),
        None => format!("{address} resolves to no address"),
    })
}

/// Whether the server at the other end of `stream` answers HTTP/2's preface with SETTINGS.
fn answers_http2(mut stream: TcpStream) -> std::result::Result<(), String> {
    let failed = |e: std::io::Error| format!("the server does not answer as a gRPC server: {e}");
    stream
        .set_read_timeout(Some(ANSWER_TIMEOUT))
        .and_then(|()| stream.set_write_timeout(Some(ANSWER_TIMEOUT)))
        .map_err(failed)?;
    stream
        .write_all(HTTP2_PREFACE)
        .and_then(|()| stream.write_all(&EMPTY_SETTINGS_FRAME))
        .map_err(failed)?;
    let mut header = [0u8; 9];
    stream.read_exact(&mut header).map_err(failed)?;
    if header[3] == SETTINGS {
        Ok(())
    } else {
        Err(format!(
            "the server answers, but not as a gRPC (HTTP/2) server: its first bytes are {:?}",
            String::from_utf8_lossy(&header)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::TcpListener;
    use std::thread::JoinHandle;

    /// A local server that reads what the check sends (until it has the preface and one frame
    /// header), answers `answer`, and gives back what it read.
    fn server(answer: &'static [u8]) -> (String, JoinHandle<Vec<u8>>) {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let url = format!(
            "rerun+http://127.0.0.1:{}/proxy",
            listener.local_addr().unwrap().port()
        );
        let handle = std::thread::spawn(move || {
            let (mut stream, _) = listener.accept().unwrap();
            let mut received = vec![0u8; HTTP2_PREFACE.len() + EMPTY_SETTINGS_FRAME.len()];
            stream.read_exact(&mut received).unwrap();
            stream.write_all(answer).unwrap();
            // Held open until the check has read the answer and closed its end.
            let _ = stream.read(&mut [0u8; 1]);
            received
        });
        (url, handle)
    }

    #[test]
    fn an_http2_server_passes_the_check_which_sends_the_rfc_preface() {
        // A server's SETTINGS frame with one setting (MAX_CONCURRENT_STREAMS = 100).
        let (url, server) = server(&[0, 0, 6, 0x4, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 100]);
        let viewer = LiveViewer::connect(&url).unwrap();
        assert_eq!(viewer.url(), url);
        drop(viewer);
        let received = server.join().unwrap();
        assert_eq!(&received[..24], b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n");
        assert_eq!(received[24..], [0, 0, 0, 4, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn a_server_of_another_protocol_is_refused() {
        let (url, server) = server(b"HTTP/1.1 400 Bad Request\r\n\r\n");
        let e = LiveViewer::connect(&url).unwrap_err().to_string();
        assert!(e.contains(&url) && e.contains("not as a gRPC"), "{e}");
        server.join().unwrap();
    }

    #[test]
    fn a_silent_server_is_refused_after_the_timeout() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let url = format!(
            "rerun+http://127.0.0.1:{}/proxy",
            listener.local_addr().unwrap().port()
        );
        // The listener accepts (the kernel completes the handshake) and never answers.
        let e = LiveViewer::connect(&url).unwrap_err().to_string();
        assert!(e.contains("does not answer"), "{e}");
        drop(listener);
    }

    #[test]
    fn a_closed_port_is_refused() {
        let port = {
            let listener = TcpListener::bind("127.0.0.1:0").unwrap();
            listener.local_addr().unwrap().port()
        };
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        let e = LiveViewer::connect(&url).unwrap_err().to_string();
        assert!(
            e.contains(&url) && e.contains("nothing is listening"),
            "{e}"
        );
    }

    #[test]
    fn the_default_address_is_reruns() {
        assert_eq!(DEFAULT_VIEWER_URL, rerun::DEFAULT_CONNECT_URL);
    }

    #[test]
    fn an_address_that_is_not_a_viewers_is_refused_before_any_connection() {
        for url in [
            "localhost:9876",
            "http://127.0.0.1:9876/proxy",
            "rerun+http://127.0.0.1:9876/catalog",
        ] {
            let e = LiveViewer::connect(url).unwrap_err().to_string();
            assert!(e.contains(url) && e.contains("expected e.g."), "{url}: {e}");
        }
    }
}
