//! `biopilot replay FILE.mcap`: publishes the recorded `/cockpit/accel` stream into a running
//! lockstep `pilot_node` and compares its answers with the recorded `/pilot/inceptors`, bit
//! for bit (issue 19). Samples go out in file order with at most `--window` outputs
//! outstanding, so that a reliable reader of modest depth loses nothing.
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context as _, Result};
use biopilot::ros::dds_setup::{publisher, start_node, subscription};
use biopilot::ros::mcap_read::{read_topic, topics};
use biopilot::ros::messages::{AccelStamped, InceptorDeflection};
use biopilot::ros::params::Reliability;
use biopilot::ros::qos;
use clap::Args;
use futures::StreamExt;
use serde_json::json;

use super::output::print_json;

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A recording of `pilot_node` (`-p record:=FILE.mcap`) or of a simulator's topics
    pub file: PathBuf,
    /// Topic whose AccelStamped messages are published
    #[arg(long, default_value = "/cockpit/accel")]
    pub input_topic: String,
    /// Topic of the node's InceptorDeflection answers (subscribed, and read from the file
    /// for the comparison)
    #[arg(long, default_value = "/pilot/inceptors")]
    pub output_topic: String,
    /// Answers outstanding at most (keep it below the node's qos.input.depth)
    #[arg(long, default_value_t = 32)]
    pub window: usize,
    /// Give up when the node has not answered for this long, s
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
    /// Exit 1 unless every recorded output is reproduced bit for bit
    #[arg(long)]
    pub check: bool,
    /// Print the result as JSON
    #[arg(long)]
    pub json: bool,
}

/// What was compared.
#[derive(Debug, Default)]
struct Outcome {
    published: usize,
    answers: usize,
    compared: usize,
    identical: usize,
    missing: usize,
    max_abs_diff: f64,
    first_difference: Option<String>,
}

fn same(a: &InceptorDeflection, b: &InceptorDeflection) -> bool {
    a.header == b.header
        && a.collective.to_bits() == b.collective.to_bits()
        && a.cyclic_longitudinal.to_bits() == b.cyclic_longitudinal.to_bits()
        && a.cyclic_lateral.to_bits() == b.cyclic_lateral.to_bits()
        && a.input_stamp == b.input_stamp
        && a.step == b.step
}

pub fn run(args: &ReplayArgs) -> Result<()> {
    let data = std::fs::read(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    let known = topics(&data).map_err(|e| anyhow!("{}: {e}", args.file.display()))?;
    if !known.iter().any(|(t, _)| *t == args.input_topic) {
        bail!(
            "{}: no topic {} (topics: {})",
            args.file.display(),
            args.input_topic,
            known
                .iter()
                .map(|(t, s)| format!("{t} [{s}]"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let inputs =
        read_topic::<AccelStamped>(&data, &args.input_topic).map_err(|e| anyhow!("{e}"))?;
    let recorded = if known.iter().any(|(t, _)| *t == args.output_topic) {
        read_topic::<InceptorDeflection>(&data, &args.output_topic).map_err(|e| anyhow!("{e}"))?
    } else {
        Vec::new()
    };
    if args.check && recorded.is_empty() {
        bail!(
            "--check: {} has no {} to compare with",
            args.file.display(),
            args.output_topic
        );
    }
    if args.window == 0 {
        bail!("--window must be at least 1");
    }
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let out = rt.block_on(replay(
        args,
        inputs.into_iter().map(|r| r.msg).collect(),
        recorded.into_iter().map(|r| r.msg).collect(),
    ))?;
    let ok = out.missing == 0 && out.compared == out.identical && out.compared > 0;
    if args.json {
        print_json(&json!({
            "file": args.file.display().to_string(),
            "published": out.published,
            "answers": out.answers,
            "compared": out.compared,
            "identical": out.identical,
            "missing": out.missing,
            "max_abs_diff": out.max_abs_diff,
            "first_difference": out.first_difference,
            "bit_identical": ok,
        }))?;
    } else {
        println!(
            "replayed {} samples of {}: {} answers, {} compared with the recording, {} bit-identical, {} missing, max |difference| {:e} rad",
            out.published,
            args.input_topic,
            out.answers,
            out.compared,
            out.identical,
            out.missing,
            out.max_abs_diff
        );
        if let Some(d) = &out.first_difference {
            println!("first difference: {d}");
        }
    }
    if args.check && !ok {
        std::process::exit(1);
    }
    Ok(())
}

async fn replay(
    args: &ReplayArgs,
    inputs: Vec<AccelStamped>,
    recorded: Vec<InceptorDeflection>,
) -> Result<Outcome> {
    // No crash notice: a short-lived tool whose peers need not drop it early.
    let (mut node, _context, _) =
        start_node("biopilot replay", "/", "biopilot_replay", Vec::new(), false)
            .map_err(|e| anyhow!(e))?;
    let depth = (args.window * 4).max(100);
    let pub_in = publisher::<AccelStamped>(
        &mut node,
        &args.input_topic,
        qos::profile(Reliability::Reliable, depth),
        "input",
    )
    .map_err(|e| anyhow!(e))?;
    let sub_out = subscription::<InceptorDeflection>(
        &mut node,
        &args.output_topic,
        qos::profile(Reliability::Reliable, depth.max(10_000)),
        "output",
    )
    .map_err(|e| anyhow!(e))?;
    let spinner = node.spinner().map_err(|e| anyhow!("DDS spinner: {e:?}"))?;
    tokio::spawn(spinner.spin());
    let timeout = Duration::from_secs_f64(args.timeout);
    // The node must be there (both directions matched) before the first sample.
    tokio::time::timeout(timeout, async {
        pub_in.wait_for_subscription(&node).await;
        sub_out.wait_for_publisher(&node).await;
    })
    .await
    .map_err(|_| {
        anyhow!(
            "no node subscribes {} and publishes {} (is a lockstep pilot_node running?)",
            args.input_topic,
            args.output_topic
        )
    })?;
    // Which inputs the recording answered (a rejected sample gets no answer).
    let expected: BTreeSet<i64> = if recorded.is_empty() {
        inputs.iter().map(|m| m.header.stamp.to_nanos()).collect()
    } else {
        recorded.iter().map(|r| r.input_stamp.to_nanos()).collect()
    };
    let mut by_stamp: BTreeMap<i64, InceptorDeflection> = BTreeMap::new();
    let mut stream = std::pin::pin!(sub_out.async_stream());
    let mut outstanding = 0usize;
    let mut out = Outcome::default();
    let mut answers: Vec<InceptorDeflection> = Vec::new();
    let mut last_progress = Instant::now();
    let mut it = inputs.iter().peekable();
    loop {
        // Send while the window has room.
        while outstanding < args.window {
            let Some(m) = it.next() else { break };
            if expected.contains(&m.header.stamp.to_nanos()) {
                outstanding += 1;
            }
            pub_in
                .async_publish(m.clone())
                .await
                .map_err(|e| anyhow!("publish: {e:?}"))?;
            out.published += 1;
        }
        if outstanding == 0 && it.peek().is_none() {
            break;
        }
        match tokio::time::timeout(Duration::from_millis(200), stream.next()).await {
            Ok(Some(Ok((msg, _)))) => {
                if expected.contains(&msg.input_stamp.to_nanos()) {
                    outstanding = outstanding.saturating_sub(1);
                }
                answers.push(msg);
                last_progress = Instant::now();
            }
            Ok(Some(Err(e))) => bail!("undecodable answer: {e:?}"),
            Ok(None) => bail!("the answer stream ended"),
            Err(_) if last_progress.elapsed() > timeout => {
                note_missing(&mut out, outstanding);
                break;
            }
            Err(_) => {}
        }
    }
    out.answers = answers.len();
    for a in answers {
        by_stamp.insert(a.input_stamp.to_nanos(), a);
    }
    for r in &recorded {
        match by_stamp.get(&r.input_stamp.to_nanos()) {
            None => out.missing += 1,
            Some(a) => {
                out.compared += 1;
                if same(a, r) {
                    out.identical += 1;
                } else {
                    let d = [
                        a.collective - r.collective,
                        a.cyclic_longitudinal - r.cyclic_longitudinal,
                        a.cyclic_lateral - r.cyclic_lateral,
                    ]
                    .iter()
                    .fold(0.0f64, |m, x| m.max(x.abs()));
                    out.max_abs_diff = out.max_abs_diff.max(d);
                    out.first_difference.get_or_insert_with(|| {
                        format!(
                            "input stamp {} ns: recorded {r:?}, replayed {a:?}",
                            r.input_stamp.to_nanos()
                        )
                    });
                }
            }
        }
    }
    node.stop_spinner();
    Ok(out)
}

fn note_missing(out: &mut Outcome, outstanding: usize) {
    out.first_difference.get_or_insert_with(|| {
        format!("the node stopped answering with {outstanding} answers outstanding")
    });
}
