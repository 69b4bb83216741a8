//! The ROS plumbing both nodes run next to their data path (issue 19): the parameter
//! services (`param_server`), the peer check (`peer_check`) and the `/rosout` publisher
//! (`ros_log`), all on the node's I/O runtime, none on a step thread.
use std::sync::Arc;

use ros2_client::{Context, Node, ParameterValue, Publisher};
use tokio::sync::watch;

use super::dds_setup::publisher;
use super::media::{Media, Tap};
use super::param_server::{ParamHandler, ParamServer};
use super::peer_check::{Direction, LocalEndpoint, PeerCheck};
use super::ros_log::{self, RosLog};

pub struct Services {
    params: ParamServer,
    peers: PeerCheck,
    rosout: Option<(Publisher<RosLog>, Tap, std::sync::mpsc::Receiver<RosLog>)>,
}

impl Services {
    /// Creates the services of node `fq_name`; `locals` are the node's data endpoints
    /// (the `/rosout` writer is added here).
    pub fn create(
        node: &mut Node,
        context: &Context,
        fq_name: &str,
        media: &Media,
        handler: Arc<dyn ParamHandler>,
        mut locals: Vec<LocalEndpoint>,
    ) -> Result<Services, String> {
        let dp = context.domain_participant();
        let who = fq_name.to_string();
        let on_change = Box::new(move |changes: &[(String, ParameterValue)]| {
            for (n, v) in changes {
                log::info!(target: "biopilot::params", "{who}: parameter {n} set to {v:?}");
            }
        });
        let params = ParamServer::create(&dp, fq_name, handler, on_change)?;
        let rosout_qos = ros_log::rosout_qos();
        let rosout = match ros_log::take_queue() {
            Some(rx) => {
                let p = publisher::<RosLog>(node, "/rosout", rosout_qos.clone(), "rosout")?;
                let tap = Tap::new::<RosLog>(media, "/rosout", &rosout_qos)?;
                locals.push(LocalEndpoint::new::<RosLog>(
                    "/rosout",
                    Direction::Publication,
                    &rosout_qos,
                ));
                Some((p, tap, rx))
            }
            None => None,
        };
        Ok(Services {
            params,
            peers: PeerCheck::new(dp, locals),
            rosout,
        })
    }

    /// Runs until `stop` changes.
    pub async fn run(self, stop: watch::Receiver<bool>) {
        let Services {
            params,
            peers,
            rosout,
        } = self;
        let publish_rosout = async {
            let Some((p, tap, rx)) = rosout else { return };
            ros_log::rosout_task(
                rx,
                |rec| {
                    tap.log(&rec);
                    let p = &p;
                    async move {
                        let _ = p.async_publish(rec).await;
                    }
                },
                stop.clone(),
            )
            .await;
            ros_log::close_queue();
        };
        tokio::join!(
            params.run(stop.clone()),
            peers.run(stop.clone()),
            publish_rosout
        );
    }
}
