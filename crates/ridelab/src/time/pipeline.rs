//! A [`TimeSink`] run on a second thread: the computation hands each block through a bounded
//! queue and goes on stepping while the sink formats and writes it (CSV of a long run is as much
//! work as the run). The sinks themselves live in `time::response` and `report::time_table`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::time::response::{SolverStats, TimeSink};

/// Blocks in flight between the run and the sink: memory stays a few blocks whatever the run's
/// length, and a sink that stops (a closed pipe) is noticed within this many blocks.
pub const PIPELINE_DEPTH: usize = 4;

enum Message {
    Start(Vec<Channel>, String),
    Block(Vec<f64>, Vec<f64>),
    Finish(SolverStats),
}

/// The run's side of the queue.
struct Relay<'a> {
    queue: SyncSender<Message>,
    stopped: &'a AtomicBool,
}

impl Relay<'_> {
    fn send(&self, m: Message) -> bool {
        // a send fails only once the sink's thread has gone (it stopped or failed)
        self.queue.send(m).is_ok() && !self.stopped.load(Ordering::Relaxed)
    }
}

impl TimeSink for Relay<'_> {
    fn start(&mut self, channels: &[Channel], method: &str) -> Result<()> {
        self.send(Message::Start(channels.to_vec(), method.to_string()));
        Ok(())
    }

    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        Ok(self.send(Message::Block(time_s.to_vec(), values.to_vec())))
    }

    fn finish(&mut self, stats: SolverStats) -> Result<()> {
        self.send(Message::Finish(stats));
        Ok(())
    }
}

/// Runs `produce` on this thread with a sink that passes every call on to `sink` on a second
/// thread, in order: the same calls, so the same output, as `produce(sink)`. A sink that
/// returns false stops the run at its next block; a sink's error is returned (before the
/// run's own: a full disk explains a stopped run, not the other way round).
pub fn pipelined<S, F>(sink: &mut S, produce: F) -> Result<()>
where
    S: TimeSink + Send,
    F: FnOnce(&mut dyn TimeSink) -> Result<()>,
{
    let stopped = AtomicBool::new(false);
    let (queue, inbox) = sync_channel(PIPELINE_DEPTH);
    std::thread::scope(|scope| {
        let writer = scope.spawn(|| drain(sink, inbox, &stopped));
        let produced = produce(&mut Relay {
            queue,
            stopped: &stopped,
        });
        // the relay (and with it the queue) is gone: the writer ends after the last block
        let written = writer
            .join()
            .unwrap_or_else(|_| Err(Error::Numerical("the output thread panicked".into())));
        written.and(produced)
    })
}

/// The sink's thread: applies each message until the sink stops or fails, then only empties
/// the queue so that the run is never left blocked on it.
fn drain<S: TimeSink>(sink: &mut S, inbox: Receiver<Message>, stopped: &AtomicBool) -> Result<()> {
    let mut outcome = Ok(());
    for m in inbox {
        if stopped.load(Ordering::Relaxed) {
            continue;
        }
        let step = match m {
            Message::Start(channels, method) => sink.start(&channels, &method).map(|_| true),
            Message::Block(t, v) => sink.block(&t, &v),
            Message::Finish(stats) => sink.finish(stats).map(|_| true),
        };
        match step {
            Ok(true) => {}
            Ok(false) => stopped.store(true, Ordering::Relaxed),
            Err(e) => {
                stopped.store(true, Ordering::Relaxed);
                outcome = Err(e);
            }
        }
    }
    outcome
}
