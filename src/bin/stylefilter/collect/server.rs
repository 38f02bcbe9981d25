//! The collector's HTTP side (axum on tokio): the built page as static
//! files and the answers API on the same origin.
//!
//! API (JSON bodies; every refusal is `{"error": code, "message": text}`):
//! - `POST /api/studies/{id}/participants` `{participantId, sessionKey}` →
//!   `{participantId, token}`: a participant's session starts. The session
//!   key is a secret the page makes once and keeps; asking again with the
//!   same key (a lost response) gives a fresh token, another key for the
//!   same participant id is refused (409), a closed study refuses new
//!   participants (403).
//! - `POST /api/studies/{id}/answers` with `Authorization: Bearer <participant
//!   token>`: the page's answer message (sink.js), stored idempotently.
//! - Owner only (`Authorization: Bearer <owner token>`):
//!   `GET /api/studies/{id}/results?format=csv|json` (the page's tidy CSV or
//!   JSON result file), `PUT /api/studies/{id}` (a design), `POST
//!   /api/studies/{id}/close` and `/open`.
//!
//! Tokens travel in a header, never a cookie, so any origin may call the
//! API (a page hosted elsewhere): `access-control-allow-origin: *` gives a
//! stranger's page nothing it could not send itself.

use super::db::{same_digest, sha256, Db, Refused, Registered};
use super::validate::{check_message, Invalid};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Path, Query, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use stylefilter::study::{write_csv, write_json, StudyDesign};
use tower_http::services::{ServeDir, ServeFile};

/// One answer message is one trial's rows (a few hundred bytes per scale);
/// a design with embedded clips is larger. Bodies past these are refused
/// before they are read whole.
pub const MAX_ANSWER_BODY_BYTES: usize = 64 * 1024;
pub const MAX_DESIGN_BODY_BYTES: usize = 8 * 1024 * 1024;

pub struct App {
    /// One connection: SQLite has one writer at a time anyway, and each
    /// request holds it for one short transaction.
    pub db: Mutex<Db>,
    pub owner_digest: [u8; 32],
}

/// A refusal: its status, a stable code and a message naming what is wrong.
pub struct ApiError {
    status: StatusCode,
    code: &'static str,
    message: String,
}

impl ApiError {
    fn new(status: StatusCode, code: &'static str, message: impl Into<String>) -> ApiError {
        ApiError {
            status,
            code,
            message: message.into(),
        }
    }

    fn internal(e: anyhow::Error) -> ApiError {
        eprintln!("error: {e:#}");
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "collect.internal",
            "the collector could not complete the request; it is logged on the server",
        )
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        json_response(
            self.status,
            serde_json::json!({ "error": self.code, "message": self.message }),
        )
    }
}

impl From<Refused> for ApiError {
    fn from(r: Refused) -> ApiError {
        match r {
            Refused::UnknownStudy => ApiError::new(
                StatusCode::NOT_FOUND,
                "collect.unknown_study",
                "no such study on this collector",
            ),
            Refused::Closed => ApiError::new(
                StatusCode::FORBIDDEN,
                "collect.closed",
                "this study is closed to new participants",
            ),
            Refused::ParticipantTaken => ApiError::new(
                StatusCode::CONFLICT,
                "collect.participant_taken",
                "this participant id already started the study in another browser",
            ),
            Refused::Conflict { trial_index, scale } => ApiError::new(
                StatusCode::CONFLICT,
                "collect.conflict",
                format!(
                    "trial {trial_index}, scale {scale} is already stored with a different answer; the first is kept"
                ),
            ),
        }
    }
}

impl From<Invalid> for ApiError {
    fn from(i: Invalid) -> ApiError {
        match i {
            Invalid::Malformed(m) => {
                ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "collect.malformed", m)
            }
            Invalid::NotYours(m) => ApiError::new(StatusCode::FORBIDDEN, "collect.not_yours", m),
        }
    }
}

fn json_response(status: StatusCode, body: serde_json::Value) -> Response {
    (
        status,
        [(header::CONTENT_TYPE, "application/json")],
        body.to_string(),
    )
        .into_response()
}

type ApiResult = Result<Response, ApiError>;

/// Runs a database call off the async threads.
async fn with_db<T: Send + 'static>(
    app: &Arc<App>,
    f: impl FnOnce(&mut Db) -> anyhow::Result<T> + Send + 'static,
) -> Result<T, ApiError> {
    let app = app.clone();
    tokio::task::spawn_blocking(move || {
        let mut db = app
            .db
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        f(&mut db)
    })
    .await
    .map_err(|e| ApiError::internal(anyhow::anyhow!("database task failed: {e}")))?
    .map_err(ApiError::internal)
}

fn bearer(headers: &HeaderMap) -> Option<&str> {
    let value = headers.get(header::AUTHORIZATION)?.to_str().ok()?;
    let token = value.strip_prefix("Bearer ")?.trim();
    (!token.is_empty()).then_some(token)
}

fn require_owner(app: &App, headers: &HeaderMap) -> Result<(), ApiError> {
    match bearer(headers) {
        None => Err(ApiError::new(
            StatusCode::UNAUTHORIZED,
            "collect.no_token",
            "this needs the owner token (Authorization: Bearer <token>, printed when the collector starts)",
        )),
        Some(t) if same_digest(&sha256(t), &app.owner_digest) => Ok(()),
        Some(_) => Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "collect.wrong_token",
            "the token is not this collector's owner token",
        )),
    }
}

fn body(body: Result<Bytes, BytesRejection>, limit: usize) -> Result<Bytes, ApiError> {
    body.map_err(|rejection| {
        if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(
                StatusCode::PAYLOAD_TOO_LARGE,
                "collect.too_large",
                format!("the request body is over the limit of {limit} bytes"),
            )
        } else {
            ApiError::new(
                StatusCode::BAD_REQUEST,
                "collect.body",
                format!(
                    "the request body could not be read: {}",
                    rejection.body_text()
                ),
            )
        }
    })
}

fn parse_json<'a, T: Deserialize<'a>>(bytes: &'a [u8], what: &str) -> Result<T, ApiError> {
    serde_json::from_slice(bytes).map_err(|e| {
        ApiError::new(
            StatusCode::BAD_REQUEST,
            "collect.malformed",
            format!("{what} is not valid: {e}"),
        )
    })
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct StartRequest {
    participant_id: String,
    session_key: String,
}

/// Participant ids come from URL parameters (Prolific's PROLIFIC_PID):
/// short printable text. Session keys are the page's random hex.
const MAX_ID_CHARS: usize = 200;
const MIN_SESSION_KEY_CHARS: usize = 16;

async fn start_participant(
    State(app): State<Arc<App>>,
    Path(study_id): Path<String>,
    raw: Result<Bytes, BytesRejection>,
) -> ApiResult {
    let raw = body(raw, MAX_ANSWER_BODY_BYTES)?;
    let req: StartRequest = parse_json(&raw, "the session start {participantId, sessionKey}")?;
    let malformed =
        |m: &str| ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "collect.malformed", m);
    if req.participant_id.trim().is_empty()
        || req.participant_id.chars().count() > MAX_ID_CHARS
        || req.participant_id.chars().any(char::is_control)
    {
        return Err(malformed(
            "participantId must be 1 to 200 characters of printable text",
        ));
    }
    if req.session_key.len() < MIN_SESSION_KEY_CHARS || req.session_key.len() > MAX_ID_CHARS {
        return Err(malformed(
            "sessionKey must be a random string of 16 to 200 characters",
        ));
    }
    let participant = req.participant_id.clone();
    let token = with_db(&app, move |db| {
        db.register_participant(&study_id, &req.participant_id, &req.session_key)
    })
    .await??;
    Ok(json_response(
        StatusCode::OK,
        serde_json::json!({ "participantId": participant, "token": token }),
    ))
}

async fn post_answers(
    State(app): State<Arc<App>>,
    Path(study_id): Path<String>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> ApiResult {
    let Some(token) = bearer(&headers).map(str::to_string) else {
        return Err(ApiError::new(
            StatusCode::UNAUTHORIZED,
            "collect.no_token",
            "answers need the participant token (Authorization: Bearer <token>) the session start gave",
        ));
    };
    let raw = body(raw, MAX_ANSWER_BODY_BYTES)?;
    let message = parse_json(&raw, "the answer message")?;
    let stored = with_db(&app, move |db| {
        let Some(participant) = db.participant_for_token(&study_id, &token)? else {
            return Ok(Err(ApiError::new(
                StatusCode::UNAUTHORIZED,
                "collect.wrong_token",
                "the token is not a participant token of this study (start the session again)",
            )));
        };
        let Some(study) = db.study(&study_id)? else {
            return Ok(Err(Refused::UnknownStudy.into()));
        };
        let rows = match check_message(&study.design, &participant, message) {
            Ok(rows) => rows,
            Err(invalid) => return Ok(Err(invalid.into())),
        };
        Ok(db
            .store_answers(&study_id, &participant, &rows)?
            .map_err(ApiError::from))
    })
    .await??;
    Ok(json_response(
        StatusCode::OK,
        serde_json::json!({ "stored": stored.stored, "duplicates": stored.duplicates }),
    ))
}

#[derive(Deserialize)]
struct ResultsQuery {
    format: Option<String>,
}

async fn get_results(
    State(app): State<Arc<App>>,
    Path(study_id): Path<String>,
    Query(query): Query<ResultsQuery>,
    headers: HeaderMap,
) -> ApiResult {
    require_owner(&app, &headers)?;
    let csv = match query.format.as_deref() {
        None | Some("csv") => true,
        Some("json") => false,
        Some(other) => {
            return Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                "collect.format",
                format!("format {other:?} is not csv or json"),
            ))
        }
    };
    let id = study_id.clone();
    let rows = with_db(&app, move |db| {
        Ok(match db.study(&id)? {
            None => None,
            Some(_) => Some(db.responses(&id)?),
        })
    })
    .await?
    .ok_or(ApiError::from(Refused::UnknownStudy))?;
    let (text, kind, ext) = if csv {
        (write_csv(&rows), "text/csv; charset=utf-8", "csv")
    } else {
        (write_json(&rows), "application/json", "json")
    };
    let disposition = format!("attachment; filename=\"results.{ext}\"");
    Ok((
        StatusCode::OK,
        [
            (header::CONTENT_TYPE, kind.to_string()),
            (header::CONTENT_DISPOSITION, disposition),
        ],
        text,
    )
        .into_response())
}

async fn put_study(
    State(app): State<Arc<App>>,
    Path(study_id): Path<String>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> ApiResult {
    require_owner(&app, &headers)?;
    let raw = body(raw, MAX_DESIGN_BODY_BYTES)?;
    let text = std::str::from_utf8(&raw).map_err(|_| {
        ApiError::new(
            StatusCode::BAD_REQUEST,
            "collect.malformed",
            "the design is not UTF-8 text",
        )
    })?;
    let design = StudyDesign::from_json("design", text).map_err(|e| {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "collect.design",
            e.to_string(),
        )
    })?;
    if design.id != study_id {
        return Err(ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "collect.design",
            format!(
                "the design's id {:?} is not the study id in the URL {study_id:?}",
                design.id
            ),
        ));
    }
    let outcome = with_db(&app, move |db| db.put_study(&design)).await?;
    let status = if outcome == Registered::Created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    Ok(json_response(
        status,
        serde_json::json!({ "id": study_id, "registered": format!("{outcome:?}").to_lowercase() }),
    ))
}

async fn set_open(app: Arc<App>, headers: HeaderMap, study_id: String, open: bool) -> ApiResult {
    require_owner(&app, &headers)?;
    let id = study_id.clone();
    with_db(&app, move |db| db.set_open(&id, open)).await??;
    Ok(json_response(
        StatusCode::OK,
        serde_json::json!({ "id": study_id, "open": open }),
    ))
}

/// Preflight for a page on another origin: the API takes a bearer header
/// and a JSON body.
async fn preflight() -> Response {
    (
        StatusCode::NO_CONTENT,
        [
            (
                header::ACCESS_CONTROL_ALLOW_METHODS,
                "GET, POST, PUT, OPTIONS",
            ),
            (
                header::ACCESS_CONTROL_ALLOW_HEADERS,
                "authorization, content-type",
            ),
            (header::ACCESS_CONTROL_MAX_AGE, "600"),
        ],
    )
        .into_response()
}

async fn api_headers(mut res: Response) -> Response {
    let h = res.headers_mut();
    h.insert(
        header::ACCESS_CONTROL_ALLOW_ORIGIN,
        HeaderValue::from_static("*"),
    );
    // Answers and results must never sit in a shared cache.
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    res
}

async fn static_headers(mut res: Response) -> Response {
    // The page is rebuilt in place (scripts/build-web.sh): revalidate.
    res.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    res
}

async fn common_headers(mut res: Response) -> Response {
    let h = res.headers_mut();
    // Nothing served is ever to be sniffed into another type (an answer's
    // text as HTML), and the fragment's study link never leaves in a Referer.
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    res
}

/// The collector's routes. Static files are only the page's own folders
/// and pages: the database may live in the app folder and must never be
/// served.
pub fn router(app: Arc<App>, app_dir: PathBuf, dataset_dir: Option<PathBuf>) -> Router {
    let api = Router::new()
        .route(
            "/studies/{id}/participants",
            post(start_participant)
                .options(preflight)
                .layer(DefaultBodyLimit::max(MAX_ANSWER_BODY_BYTES)),
        )
        .route(
            "/studies/{id}/answers",
            post(post_answers)
                .options(preflight)
                .layer(DefaultBodyLimit::max(MAX_ANSWER_BODY_BYTES)),
        )
        .route("/studies/{id}/results", get(get_results).options(preflight))
        .route(
            "/studies/{id}",
            axum::routing::put(put_study)
                .options(preflight)
                .layer(DefaultBodyLimit::max(MAX_DESIGN_BODY_BYTES)),
        )
        .route(
            "/studies/{id}/close",
            post(|State(app), headers, Path(id)| set_open(app, headers, id, false))
                .options(preflight),
        )
        .route(
            "/studies/{id}/open",
            post(|State(app), headers, Path(id)| set_open(app, headers, id, true))
                .options(preflight),
        )
        .route_layer(axum::middleware::map_response(api_headers))
        .fallback(|method: Method| async move {
            if method == Method::OPTIONS {
                return api_headers(preflight().await).await;
            }
            api_headers(
                ApiError::new(
                    StatusCode::NOT_FOUND,
                    "collect.no_route",
                    "no such API route",
                )
                .into_response(),
            )
            .await
        })
        .with_state(app);
    let mut files = Router::new()
        .route_service("/", ServeFile::new(app_dir.join("study.html")))
        .route_service("/study.html", ServeFile::new(app_dir.join("study.html")))
        .route_service("/index.html", ServeFile::new(app_dir.join("index.html")))
        .nest_service("/pkg", ServeDir::new(app_dir.join("pkg")))
        .nest_service("/www", ServeDir::new(app_dir.join("www")));
    if let Some(dir) = dataset_dir {
        files = files.nest_service("/dataset", ServeDir::new(dir));
    }
    let files = files.layer(axum::middleware::map_response(static_headers));
    Router::new()
        .nest("/api", api)
        .merge(files)
        .layer(axum::middleware::map_response(common_headers))
}
