//! `polebench serve`'s answers over plain HTTP, without a browser: an episode as the library
//! computes it, bit for bit through the JSON, and every bad request refused with its status and
//! a one-line message naming what was wrong.

#[path = "common/compared.rs"]
mod compared;
#[path = "common/serve.rs"]
mod serve;

use polebench::watch::{episode, Catalogue, Request};
use serde_json::Value;
use std::io::{Read, Write};
use std::net::TcpStream;

/// `GET path` on `addr`: the status and the body as JSON.
fn get(addr: &str, path: &str) -> (u16, Value) {
    let mut s = TcpStream::connect(addr).unwrap();
    write!(s, "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n").unwrap();
    let mut answer = String::new();
    s.read_to_string(&mut answer).unwrap();
    let status = answer.split_whitespace().nth(1).unwrap().parse().unwrap();
    let body = &answer[answer.find("\r\n\r\n").unwrap() + 4..];
    (status, serde_json::from_str(body).unwrap_or(Value::String(body.to_string())))
}

#[test]
fn episodes_come_back_bit_for_bit_and_bad_requests_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    compared::compared_runs(dir.path(), 11);
    let (_server, url) = serve::serve(dir.path());
    let addr = url.trim_start_matches("http://").to_string();

    // The served episode is the library's, every state to the bit.
    let (status, body) =
        get(&addr, "/api/episode?c=ppo-seed-3&theta_dot0=1.5&x_dot0=-0.25&force=0.75&noise=0.01");
    assert_eq!(status, 200, "{body}");
    let cat = Catalogue::open(dir.path()).unwrap();
    let mut r = Request::nominal(1.5, -0.25);
    (r.knobs[2], r.knobs[3]) = (0.75, 0.01);
    let t = episode(cat.entry("ppo-seed-3").unwrap().controller.as_ref(), &r).unwrap();
    let served: Vec<Vec<f64>> = serde_json::from_value(body["states"].clone()).unwrap();
    assert_eq!(served.len(), t.states.len());
    for (a, b) in served.iter().zip(&t.states) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "{a:?} != {b:?}");
    }
    assert_eq!(body["failed_at"], serde_json::json!(t.failed_at));
    let (status, cat_body) = get(&addr, "/api/catalogue");
    assert_eq!(status, 200);
    assert_eq!(cat_body["controllers"].as_array().unwrap().len(), 3);

    let refused = [
        ("/api/episode?theta_dot0=1&x_dot0=0", 400, "c: missing"),
        ("/api/episode?c=lqr&x_dot0=0", 400, "theta_dot0: missing"),
        ("/api/episode?c=lqr&theta_dot0=abc&x_dot0=0", 400, "`abc` is not a number"),
        ("/api/episode?c=lqr&theta_dot0=11&x_dot0=0", 400, "outside [−10, 10]"),
        ("/api/episode?c=lqr&theta_dot0=1&x_dot0=0&force=2", 400, "outside [0, 1]"),
        ("/api/episode?c=lqr&theta_dot0=1&x_dot0=0&delay=1.5", 400, "whole number"),
        ("/api/episode?c=lqr&theta_dot0=1&x_dot0=0&seed=-1", 400, "seed"),
        ("/api/episode?c=nope&theta_dot0=1&x_dot0=0", 404, "lqr, ppo-seed-3, ppo-seed-5"),
        ("/elsewhere", 404, "the page is at /"),
    ];
    for (path, code, needle) in refused {
        let (status, body) = get(&addr, path);
        let message = body["error"].as_str().unwrap_or_else(|| panic!("{path}: no error in {body}"));
        assert_eq!(status, code, "{path}: {message}");
        assert!(message.contains(needle) && !message.contains('\n'), "{path}: {message}");
    }
}
