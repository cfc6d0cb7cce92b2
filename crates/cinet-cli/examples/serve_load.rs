//! A load generator for `cinet serve` (`bench/serve.sh` runs it): POSTs the
//! scenes of a file to one route from several clients at once, each on one
//! kept-alive connection, and prints requests per second and latency
//! percentiles as one JSON line. Bounded by a request count and a time.
//!
//!     cargo run --release -p cinet-cli --example serve_load -- ADDR ROUTE SCENES \
//!         [--requests N] [--clients C] [--seconds S]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: serve_load ADDR ROUTE SCENES [--requests N] [--clients C] [--seconds S]");
        std::process::exit(2);
    }
    let flag = |name: &str, default: f64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |v| v.parse().expect("a number"))
    };
    let (addr, route) = (args[0].clone(), args[1].clone());
    let scenes: Vec<String> = std::fs::read_to_string(&args[2])
        .expect("the scenes file")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(str::to_owned)
        .collect();
    let (requests, clients) =
        (flag("--requests", 2000.0) as usize, flag("--clients", 4.0) as usize);
    let limit = Duration::from_secs_f64(flag("--seconds", 30.0));
    let start = Instant::now();
    let per = requests.div_ceil(clients);
    let threads: Vec<_> = (0..clients)
        .map(|c| {
            let (addr, route) = (addr.clone(), route.clone());
            let mine: Vec<String> =
                (0..per).map(|i| scenes[(c * per + i) % scenes.len()].clone()).collect();
            std::thread::spawn(move || client(&addr, &route, &mine, start, limit))
        })
        .collect();
    let mut lat = vec![];
    for (c, t) in threads.into_iter().enumerate() {
        match t.join() {
            Ok(Ok(mine)) => lat.extend(mine),
            Ok(Err(e)) => {
                eprintln!("serve_load: client {c} on {addr}{route}: {e}");
                std::process::exit(1);
            }
            Err(_) => {
                eprintln!("serve_load: client {c} panicked");
                std::process::exit(1);
            }
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    lat.sort_by(f64::total_cmp);
    let pct = |p: f64| lat.get(((lat.len() as f64 * p) as usize).min(lat.len().saturating_sub(1)));
    println!(
        "{{\"route\": \"{route}\", \"requests\": {}, \"clients\": {clients}, \"seconds\": {seconds:.3}, \
         \"requests_per_second\": {:.0}, \"p50_ms\": {:.3}, \"p99_ms\": {:.3}}}",
        lat.len(),
        lat.len() as f64 / seconds,
        pct(0.5).copied().unwrap_or(f64::NAN),
        pct(0.99).copied().unwrap_or(f64::NAN)
    );
}

/// Sends `bodies` one after another on one connection; the latency of each, in ms.
fn client(
    addr: &str,
    route: &str,
    bodies: &[String],
    start: Instant,
    limit: Duration,
) -> Result<Vec<f64>, String> {
    let stream = TcpStream::connect(addr).map_err(|e| format!("connecting: {e}"))?;
    stream.set_nodelay(true).map_err(|e| format!("nodelay: {e}"))?;
    let mut reader = BufReader::new(stream.try_clone().map_err(|e| format!("cloning: {e}"))?);
    let mut writer = stream;
    let mut out = Vec::with_capacity(bodies.len());
    for body in bodies {
        if start.elapsed() > limit {
            break;
        }
        let t = Instant::now();
        write!(
            writer,
            "POST {route} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        )
        .map_err(|e| format!("request {}: writing: {e}", out.len()))?;
        let mut len = 0usize;
        let mut line = String::new();
        loop {
            line.clear();
            reader
                .read_line(&mut line)
                .map_err(|e| format!("request {}: reading: {e}", out.len()))?;
            if line.is_empty() {
                return Err(format!("request {}: the server closed the connection", out.len()));
            }
            if line == "\r\n" {
                break;
            }
            if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                len = v.trim().parse().map_err(|_| format!("a bad Content-Length: {line:?}"))?;
            }
        }
        let mut buf = vec![0; len];
        reader.read_exact(&mut buf).map_err(|e| format!("request {}: the body: {e}", out.len()))?;
        out.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok(out)
}
