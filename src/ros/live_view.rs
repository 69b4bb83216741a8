//! The live view of `media`: a Foxglove WebSocket server (`foxglove` crate, protocol
//! `foxglove.websocket.v1`) offering the node's topics as `cdr` channels with `ros2msg`
//! schemas, the same bytes the MCAP file gets. Foxglove (app or web) connects with
//! "Foxglove WebSocket" to `ws://HOST:PORT`; the shipped layouts are in `layouts/`.
//!
//! The server runs on a tokio runtime of its own (one worker, `foxglove-ws`), so that
//! neither the node's I/O thread nor its step thread ever serves a client. Messages are
//! handed to it on the media thread; a slow client loses messages in its own bounded queue.
use std::collections::BTreeMap;
use std::sync::Arc;

use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServerHandle};

use super::media_item::{ChannelInfo, Item};

pub struct LiveView {
    runtime: Option<tokio::runtime::Runtime>,
    server: Option<WebSocketServerHandle>,
    context: Arc<Context>,
    channels: BTreeMap<u16, Arc<RawChannel>>,
    port: u16,
    sent: u64,
}

impl LiveView {
    /// Binds `host:port` (port 0: any free port, see [`Self::port`]).
    pub fn start(host: &str, port: u16, node: &str) -> Result<LiveView, String> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("foxglove-ws")
            .enable_all()
            .build()
            .map_err(|e| format!("cannot start the live-view runtime: {e}"))?;
        let context = Context::new();
        let server = context
            .websocket_server()
            .name(format!("biopilot {node}"))
            .bind(host, port)
            .tokio_runtime(runtime.handle());
        // Started from a plain thread: the caller may be inside another tokio runtime,
        // where blocking on this one would panic.
        let handle = std::thread::scope(|s| {
            s.spawn(|| runtime.block_on(server.start()))
                .join()
                .map_err(|_| "the live-view start-up panicked".to_string())
        })?
        .map_err(|e| format!("cannot serve Foxglove on {host}:{port}: {e}"))?;
        let port = handle.port();
        Ok(LiveView {
            runtime: Some(runtime),
            server: Some(handle),
            context,
            channels: BTreeMap::new(),
            port,
            sent: 0,
        })
    }

    pub fn port(&self) -> u16 {
        self.port
    }

    pub(super) fn handle(&mut self, item: &Item) {
        match item {
            Item::Channel(id, info) => self.add_channel(*id, info),
            Item::Message {
                chan,
                log_time_ns,
                data,
                ..
            } => {
                if let Some(c) = self.channels.get(chan) {
                    if c.has_sinks() {
                        c.log_with_meta(data, PartialMetadata::with_log_time(*log_time_ns));
                        self.sent += 1;
                    }
                }
            }
        }
    }

    fn add_channel(&mut self, id: u16, info: &ChannelInfo) {
        let built = self
            .context
            .channel_builder(info.topic.clone())
            .message_encoding("cdr")
            .schema(Schema::new(
                info.type_name.clone(),
                "ros2msg",
                info.schema.clone().into_bytes(),
            ))
            .metadata(info.metadata.clone())
            .build_raw();
        match built {
            Ok(c) => {
                self.channels.insert(id, c);
            }
            Err(e) => note!("media: live view: cannot offer {}: {e}", info.topic),
        }
    }

    /// Stops the server; returns a summary line.
    pub fn stop(mut self) -> String {
        if let Some(server) = self.server.take() {
            let shutdown = server.stop();
            if let Some(rt) = &self.runtime {
                let _ = std::thread::scope(|s| s.spawn(|| rt.block_on(shutdown.wait())).join());
            }
        }
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(std::time::Duration::from_millis(500));
        }
        format!(
            "live view on port {}: {} messages sent to clients",
            self.port, self.sent
        )
    }
}
