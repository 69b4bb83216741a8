//! Bare DDS echo on the same stack as pilot_node (ros2-client / RustDDS, same
//! QoS, same message types): every AccelStamped on /cockpit/accel is
//! republished at once as an InceptorDeflection on /pilot/inceptors with
//! `input_stamp` = its stamp and `collective` = accel.z. No model, no step
//! thread, no rings: the baseline for the round-trip benchmark
//! (tests/harness/bench_roundtrip.py). Run inside netns-run:
//!   cargo run --release --example dds_echo
use futures::StreamExt;
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions};

use biopilot::ros::messages::{AccelStamped, Header, InceptorDeflection, RosType};
use biopilot::ros::params::Reliability;
use biopilot::ros::qos;

fn main() {
    // Same runtime as pilot_node (src/pilot_node/app.rs): one current thread.
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("tokio runtime");
    rt.block_on(async {
        let context = Context::new().expect("DDS participant");
        let mut node = context
            .new_node(
                NodeName::new("/biopilot", "dds_echo").expect("name"),
                NodeOptions::new().enable_rosout(false),
            )
            .expect("node");
        let in_qos = qos::profile(Reliability::BestEffort, 10);
        let out_qos = qos::profile(Reliability::Reliable, 100);
        let t_in = node
            .create_topic(
                &Name::parse("/cockpit/accel").expect("topic"),
                MessageTypeName::new(AccelStamped::PACKAGE, AccelStamped::NAME),
                &in_qos,
            )
            .expect("topic");
        let t_out = node
            .create_topic(
                &Name::parse("/pilot/inceptors").expect("topic"),
                MessageTypeName::new(InceptorDeflection::PACKAGE, InceptorDeflection::NAME),
                &out_qos,
            )
            .expect("topic");
        let sub = node
            .create_subscription::<AccelStamped>(&t_in, Some(in_qos))
            .expect("subscription");
        let publ = node
            .create_publisher::<InceptorDeflection>(&t_out, Some(out_qos))
            .expect("publisher");
        tokio::spawn(node.spinner().expect("spinner").spin());
        eprintln!("dds_echo: running");
        let mut step = 0u64;
        let mut stream = std::pin::pin!(sub.async_stream());
        let echo = async {
            while let Some(item) = stream.next().await {
                if let Ok((msg, _)) = item {
                    step += 1;
                    let out = InceptorDeflection {
                        header: Header {
                            stamp: msg.header.stamp,
                            frame_id: "echo".into(),
                        },
                        collective: msg.accel.linear.z,
                        cyclic_longitudinal: 0.0,
                        cyclic_lateral: 0.0,
                        input_stamp: msg.header.stamp,
                        step,
                    };
                    let _ = publ.async_publish(out).await;
                }
            }
        };
        tokio::select! {
            _ = echo => {}
            _ = tokio::signal::ctrl_c() => {}
        }
        eprintln!("dds_echo: stopped after {step} messages");
    });
}
