//! A small static-file server for `strider view DIR --serve`, for browsers that restrict
//! `file://`. It listens on 127.0.0.1 only, on a free port the system picks, answers
//! `GET` and `HEAD` for files inside the folder (`/` is `viewer.html`), one connection at
//! a time, and refuses anything outside the folder.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::ViewError;

/// The longest request head read (bytes); longer requests are refused.
const MAX_HEAD: usize = 8192;

/// A bound server; [`Server::serve`] answers requests until the process ends.
pub struct Server {
    listener: TcpListener,
    root: PathBuf,
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript",
        Some("json") => "application/json",
        Some("csv") | Some("toml") | Some("md") | Some("txt") => "text/plain; charset=utf-8",
        Some("png") => "image/png",
        Some("gif") => "image/gif",
        Some("svg") => "image/svg+xml",
        _ => "application/octet-stream",
    }
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let h = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(h, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

impl Server {
    /// Binds 127.0.0.1 on a free port for the folder `root` (which must exist).
    pub fn bind(root: &Path) -> Result<Server, ViewError> {
        let root = root.canonicalize().map_err(|e| ViewError::io(root, e))?;
        if !root.is_dir() {
            return Err(ViewError::InvalidInput(format!(
                "{} is not a folder; accepted: a run's output folder",
                root.display()
            )));
        }
        let listener = TcpListener::bind(("127.0.0.1", 0)).map_err(|e| ViewError::io(&root, e))?;
        Ok(Server { listener, root })
    }

    /// The address it listens on.
    pub fn addr(&self) -> Result<SocketAddr, ViewError> {
        self.listener
            .local_addr()
            .map_err(|e| ViewError::io(&self.root, e))
    }

    /// The viewer's URL.
    pub fn url(&self) -> Result<String, ViewError> {
        Ok(format!("http://{}/viewer.html", self.addr()?))
    }

    /// Answers requests, one connection at a time; `max` bounds how many (None: forever).
    /// A failed connection is dropped; the server goes on.
    pub fn serve(&self, max: Option<usize>) {
        for (served, stream) in self.listener.incoming().enumerate() {
            if let Ok(s) = stream {
                let _ = self.answer(s);
            }
            if max.is_some_and(|m| served + 1 >= m) {
                break;
            }
        }
    }

    fn resolve(&self, target: &str) -> Option<PathBuf> {
        let path = target.split(['?', '#']).next()?;
        let path = percent_decode(path)?;
        let rel = path.trim_start_matches('/');
        let rel = if rel.is_empty() { "viewer.html" } else { rel };
        let full = self.root.join(rel).canonicalize().ok()?;
        (full.starts_with(&self.root) && full.is_file()).then_some(full)
    }

    fn answer(&self, stream: TcpStream) -> std::io::Result<()> {
        stream.set_read_timeout(Some(Duration::from_secs(5)))?;
        let mut reader = BufReader::new(stream.try_clone()?).take(MAX_HEAD as u64);
        let mut line = String::new();
        reader.read_line(&mut line)?;
        // Skip the headers (bounded by MAX_HEAD through `take`).
        let mut h = String::new();
        while reader.read_line(&mut h)? > 0 && h != "\r\n" && h != "\n" {
            h.clear();
        }
        let mut parts = line.split_whitespace();
        let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        let mut out = stream;
        let reply = |out: &mut TcpStream, status: &str, ctype: &str, body: &[u8], head: bool| {
            write!(
                out,
                "HTTP/1.1 {status}\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
                body.len()
            )?;
            if !head {
                out.write_all(body)?;
            }
            out.flush()
        };
        if method != "GET" && method != "HEAD" {
            return reply(
                &mut out,
                "405 Method Not Allowed",
                "text/plain",
                b"GET or HEAD only\n",
                false,
            );
        }
        match self.resolve(target) {
            Some(p) => match std::fs::read(&p) {
                Ok(body) => reply(
                    &mut out,
                    "200 OK",
                    content_type(&p),
                    &body,
                    method == "HEAD",
                ),
                Err(_) => reply(
                    &mut out,
                    "404 Not Found",
                    "text/plain",
                    b"not found\n",
                    false,
                ),
            },
            None => reply(
                &mut out,
                "404 Not Found",
                "text/plain",
                b"not found\n",
                false,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn get(addr: SocketAddr, target: &str) -> String {
        let mut s = TcpStream::connect(addr).unwrap();
        write!(s, "GET {target} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    }

    #[test]
    fn serves_the_folder_on_loopback_only() {
        let dir = std::env::temp_dir().join(format!("strider-view-serve-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("viewer.html"), "<p>page</p>").unwrap();
        std::fs::write(dir.join("sub/a b.csv"), "t\n1\n").unwrap();
        let server = Server::bind(&dir).unwrap();
        let addr = server.addr().unwrap();
        assert!(addr.ip().is_loopback(), "{addr}");
        assert_ne!(addr.port(), 0);
        let h = std::thread::spawn(move || server.serve(Some(4)));
        let r = get(addr, "/");
        assert!(r.starts_with("HTTP/1.1 200 OK"), "{r}");
        assert!(r.contains("text/html") && r.ends_with("<p>page</p>"), "{r}");
        let r = get(addr, "/sub/a%20b.csv?x=1");
        assert!(
            r.starts_with("HTTP/1.1 200") && r.ends_with("t\n1\n"),
            "{r}"
        );
        let r = get(addr, "/../../etc/passwd");
        assert!(r.starts_with("HTTP/1.1 404"), "{r}");
        let r = get(addr, "/missing.html");
        assert!(r.starts_with("HTTP/1.1 404"), "{r}");
        h.join().unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
