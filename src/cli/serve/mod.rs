//! `polebench serve`: a local page on which a click on a region-of-attraction map plays two
//! controllers' episodes from that start, side by side. The page only draws: the maps come from
//! `compare.json` and every episode from [`polebench::watch`], on the plant and controllers the
//! measurements use, as JSON arrays of float64 states.
//!
//! axum on tokio serves it: a well-kept HTTP stack whose handlers are plain async functions, so
//! the server is the routes below and nothing of HTTP is written here. Episodes are computed on
//! tokio's blocking threads, at most one per core at a time ([`State::permits`]); requests beyond
//! that wait in the semaphore's queue, in order.

mod api;

use super::{CliError, CliResult};
use axum::routing::get;
use axum::Router;
use polebench::watch::Catalogue;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;
use tokio::sync::Semaphore;

#[derive(clap::Args)]
pub struct Args {
    /// The run directory whose `compare.json` and baseline checkpoints the page shows.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// The port to listen on (0: any free one; the URL printed says which).
    #[arg(long, default_value_t = 8000)]
    pub port: u16,
    /// The address to listen on. Anything but the loopback makes the page reachable from other
    /// machines, with no authentication: the server warns.
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    pub bind: IpAddr,
}

/// What every request handler shares.
pub struct State {
    pub catalogue: Catalogue,
    /// One permit per core: the episodes computed at once.
    pub permits: Semaphore,
}

pub fn run(a: Args) -> CliResult {
    let catalogue = Catalogue::open(&a.runs)?;
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let state = Arc::new(State { catalogue, permits: Semaphore::new(cores) });
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(cores)
        .max_blocking_threads(cores)
        .enable_io()
        .build()
        .map_err(|e| CliError::Failed(format!("serve: could not start the server's threads: {e}")))?;
    runtime.block_on(serve(state, SocketAddr::new(a.bind, a.port), cores))
}

async fn serve(state: Arc<State>, addr: SocketAddr, cores: usize) -> CliResult {
    let listener = tokio::net::TcpListener::bind(addr)
        .await
        .map_err(|e| CliError::Failed(format!("serve: cannot listen on {addr}: {e}")))?;
    let bound = listener.local_addr().map_err(|e| CliError::Failed(format!("serve: {e}")))?;
    if !bound.ip().is_loopback() {
        eprintln!(
            "serve: warning: listening on {bound}, reachable from other machines, with no authentication"
        );
    }
    let n = state.catalogue.entries.len();
    println!(
        "polebench serve: http://{bound}/ ({n} controllers from {}; {cores} episodes at a time; Ctrl-C stops it)",
        state.catalogue.source
    );
    let app = Router::new()
        .route("/", get(api::page))
        .route("/app.js", get(api::script))
        .route("/app.css", get(api::style))
        .route("/favicon.ico", get(api::no_icon))
        .route("/api/catalogue", get(api::catalogue))
        .route("/api/episode", get(api::episode))
        .fallback(api::not_found)
        .with_state(state);
    axum::serve(listener, app)
        .with_graceful_shutdown(async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await
        .map_err(|e| CliError::Failed(format!("serve: {e}")))?;
    eprintln!("polebench serve: stopped");
    Ok(())
}
