//! The routes: the page and its script and style (compiled into the binary, nothing fetched
//! from elsewhere), the catalogue of controllers and maps, and one episode per request.

use super::State;
use axum::extract::{Query, State as Shared};
use axum::http::{header, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use axum::Json;
use polebench::watch::{self, Request, KNOBS};
use serde_json::json;
use std::collections::HashMap;
use std::sync::Arc;

const PAGE: &str = include_str!("page.html");
const SCRIPT: &str = include_str!("app.js");
const STYLE: &str = include_str!("app.css");

pub async fn page() -> Html<&'static str> {
    Html(PAGE)
}

pub async fn script() -> impl IntoResponse {
    ([(header::CONTENT_TYPE, "text/javascript; charset=utf-8")], SCRIPT)
}

pub async fn style() -> impl IntoResponse {
    ([(header::CONTENT_TYPE, "text/css; charset=utf-8")], STYLE)
}

/// No icon: an empty answer, so that a browser asking for one logs no error.
pub async fn no_icon() -> StatusCode {
    StatusCode::NO_CONTENT
}

pub async fn not_found() -> Response {
    refuse(StatusCode::NOT_FOUND, "no such page here (the page is at /)".into())
}

/// A refusal as the page shows it: `{"error": "one line"}`.
fn refuse(status: StatusCode, message: String) -> Response {
    (status, Json(json!({ "error": message }))).into_response()
}

/// The controllers (id, label, map rows as `'1'`/`'0'` strings, as `compare.json` stores them),
/// the grid, and the knobs with their bounds.
pub async fn catalogue(Shared(state): Shared<Arc<State>>) -> Json<serde_json::Value> {
    let c = &state.catalogue;
    let controllers: Vec<serde_json::Value> = c
        .entries
        .iter()
        .map(|e| {
            let rows: Vec<String> =
                e.survive.iter().map(|r| r.iter().map(|&s| if s { '1' } else { '0' }).collect()).collect();
            json!({ "id": e.id, "label": e.label, "survive": rows })
        })
        .collect();
    Json(json!({
        "source": c.source,
        "xs": c.xs,
        "ys": c.ys,
        "controllers": controllers,
        "knobs": KNOBS,
        "start_bound": watch::START_BOUND,
    }))
}

/// `name` of `q` as a number, `default` when absent; an error naming it when it is not one.
fn number(q: &HashMap<String, String>, name: &str, default: Option<f64>) -> Result<f64, String> {
    match (q.get(name), default) {
        (Some(v), _) => v.parse::<f64>().map_err(|_| format!("{name}: `{v}` is not a number")),
        (None, Some(d)) => Ok(d),
        (None, None) => Err(format!("{name}: missing (a number)")),
    }
}

/// The request `q` describes: `c` (a controller id), `theta_dot0`, `x_dot0`, each knob by its id
/// (its default when absent) and `seed`.
fn request(q: &HashMap<String, String>) -> Result<(String, Request), String> {
    let id = q.get("c").cloned().ok_or("c: missing (a controller id)")?;
    let mut knobs = [0.0; 6];
    for (k, v) in KNOBS.iter().zip(knobs.iter_mut()) {
        *v = number(q, k.id, Some(k.default))?;
    }
    let seed = match q.get("seed") {
        Some(s) => s.parse().map_err(|_| format!("seed: `{s}` is not a whole number"))?,
        None => 0,
    };
    let r = Request {
        theta_dot0: number(q, "theta_dot0", None)?,
        x_dot0: number(q, "x_dot0", None)?,
        knobs,
        seed,
    };
    r.check().map_err(|e| e.to_string())?;
    Ok((id, r))
}

/// One episode: `{"states": [[x, ẋ, θ, θ̇], …], "failed_at", "survived", "tau"}`, computed on a
/// blocking thread once a core is free.
pub async fn episode(
    Shared(state): Shared<Arc<State>>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    let (id, r) = match request(&q) {
        Ok(v) => v,
        Err(e) => return refuse(StatusCode::BAD_REQUEST, e),
    };
    let i = match state.catalogue.index(&id) {
        Ok(i) => i,
        Err(e) => return refuse(StatusCode::NOT_FOUND, e.to_string()),
    };
    let Ok(_permit) = state.permits.acquire().await else {
        return refuse(StatusCode::SERVICE_UNAVAILABLE, "the server is stopping".into());
    };
    let shared = Arc::clone(&state);
    let run = tokio::task::spawn_blocking(move || {
        watch::episode(shared.catalogue.entries[i].controller.as_ref(), &r)
    });
    match run.await {
        Ok(Ok(trace)) => Json(trace).into_response(),
        Ok(Err(e)) => refuse(StatusCode::BAD_REQUEST, e.to_string()),
        Err(e) => refuse(StatusCode::INTERNAL_SERVER_ERROR, format!("the episode did not finish: {e}")),
    }
}
