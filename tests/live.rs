//! `rosie run --live` speaks the Foxglove WebSocket protocol (`foxglove.sdk.v1`): a client that
//! connects, reads the advertised channels and subscribes receives the tree's transitions and the
//! camera's points while the mission runs, and decodes one of each. The server binds loopback
//! by default.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

use foxglove::Decode;
use foxglove::messages::PointCloud;
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

#[test]
fn the_default_address_is_loopback() {
    let out = Command::new(env!("CARGO_BIN_EXE_rosie"))
        .args(["run", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("[default: 127.0.0.1:8765]"), "{help}");
}

#[test]
fn a_client_receives_the_mission_as_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rosie"))
        .args([
            "run",
            "trees/pick_and_place.yaml",
            "--scene",
            "sim/scenes/cup.yaml",
            "--live",
            "--live-addr",
            "127.0.0.1:0",
            "--live-wait",
            "--live-pace",
            "5",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_LOG")
        .env("ROSIE_LOG_DIR", dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The server says where it listens.
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(rest) = line.strip_prefix("live: ws://") {
                let _ = tx.send(
                    rest.split_whitespace()
                        .next()
                        .unwrap_or_default()
                        .to_string(),
                );
            }
        }
    });
    let addr = rx
        .recv_timeout(Duration::from_secs(120))
        .expect("the live server's address");
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let result = runtime
        .block_on(async { tokio::time::timeout(Duration::from_secs(120), client(&addr)).await });
    let _ = child.kill();
    let _ = child.wait();
    let (transition, points) = result.expect("the client got both in time");
    assert!(transition["to"].is_string(), "{transition}");
    assert_eq!(points.frame_id, "camera");
    assert!(points.data.len() > 20 * 1000);
}

/// Connects, subscribes to the two wanted channels once they are advertised, and returns the
/// first transition and the first point cloud.
async fn client(addr: &str) -> (serde_json::Value, PointCloud) {
    let mut request = format!("ws://{addr}").into_client_request().unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, response) = tokio_tungstenite::connect_async(request).await.unwrap();
    assert_eq!(
        response.headers()["Sec-WebSocket-Protocol"],
        "foxglove.sdk.v1"
    );
    let mut topics: BTreeMap<u64, String> = BTreeMap::new();
    let mut subscribed = false;
    let mut transition: Option<serde_json::Value> = None;
    let mut points: Option<PointCloud> = None;
    while let Some(msg) = ws.next().await {
        match msg.unwrap() {
            Message::Text(text) => {
                let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                if v["op"] == "advertise" {
                    for c in v["channels"].as_array().unwrap() {
                        topics.insert(
                            c["id"].as_u64().unwrap(),
                            c["topic"].as_str().unwrap().to_string(),
                        );
                        if c["topic"] == "/camera/points" {
                            assert_eq!(c["schemaName"], "foxglove.PointCloud");
                            assert_eq!(c["encoding"], "protobuf");
                        }
                    }
                }
                let have = |t: &str| topics.values().any(|v| v == t);
                if !subscribed && have("/tree/transitions") && have("/camera/points") {
                    // Only the two wanted: the 500 Hz channels would fill the server's backlog
                    // for this client at five times real time.
                    let subs: Vec<serde_json::Value> = topics
                        .iter()
                        .filter(|(_, t)| *t == "/tree/transitions" || *t == "/camera/points")
                        .map(|(id, _)| serde_json::json!({ "id": *id as u32, "channelId": id }))
                        .collect();
                    let sub = serde_json::json!({ "op": "subscribe", "subscriptions": subs });
                    ws.send(Message::Text(sub.to_string().into()))
                        .await
                        .unwrap();
                    subscribed = true;
                }
            }
            Message::Binary(data) => {
                // Message data: opcode 1, subscription id (u32 LE), log time (u64 LE), payload.
                if data.first() != Some(&1) || data.len() < 13 {
                    continue;
                }
                let sub = u32::from_le_bytes(data[1..5].try_into().unwrap());
                let payload = &data[13..];
                match topics.get(&u64::from(sub)).map(String::as_str) {
                    Some("/tree/transitions") if transition.is_none() => {
                        transition = Some(serde_json::from_slice(payload).unwrap());
                    }
                    Some("/camera/points") if points.is_none() => {
                        points = Some(PointCloud::decode(payload).unwrap());
                    }
                    _ => {}
                }
                if let (Some(t), Some(p)) = (&transition, &points) {
                    return (t.clone(), p.clone());
                }
            }
            _ => {}
        }
    }
    panic!("the server closed before both arrived");
}
