//! A table's bytes handed to the kernel by a thread of their own ([`BackgroundWriter`]), so
//! that the run goes on formatting rows while its last megabyte is copied into the page
//! cache: on this project's machines the kernel takes 0.3–0.4 ms for each MB a buffered write
//! hands it, which is 7–16 ms of a 200 000-frame run whose curve.csv is 24–41 MB, all of it
//! on the run's own thread before.
//!
//! Written here rather than taken from a crate: what is needed is a [`Table`]'s full
//! buffer passed on whole and an empty one taken back (no copy of the megabyte), the bytes
//! in order, and the first error of the file kept and returned by the next write and by
//! [`BackgroundWriter::finish`]; a channel from the standard library and a thread do that in
//! a page (`std::io::BufWriter` copies; no crate found does the hand-over of owned blocks).
//!
//! [`Table`]: super::Table

use super::table::{Block, BlockSink};
use std::io::Write;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Full blocks waiting for the writer thread, beyond the one it is writing: with the block
/// being filled, at most this + 2 blocks (4 MiB) hold rows not yet written (one more, empty,
/// is made while a hand-over waits for room in the queue).
const QUEUED: usize = 2;

/// What the writer thread is handed: a block and how many of its bytes are the table's, or
/// bytes too long for a block (a field of more than a block), in the order they go out.
enum Piece {
    Block(Block, usize),
    Bytes(Vec<u8>),
}

/// The thread, its queue and the blocks it gives back.
struct Worker<W: Write + Send + 'static> {
    queue: SyncSender<Piece>,
    free: Receiver<Block>,
    thread: JoinHandle<std::io::Result<W>>,
}

/// A writer of a table's blocks: on a machine with more than one core, a thread of its own
/// writes them to `W` in the order handed (the table goes on with an empty block); on one
/// core, the blocks are written where they are handed, as by any `Write`. The bytes in the
/// file are the same either way (a test compares them).
///
/// A write error of the thread is returned by the next block handed after it, or by
/// [`BackgroundWriter::finish`] (no byte after a failed one is written). Dropped without
/// `finish` (an error elsewhere unwinding), it still waits for the blocks already handed to
/// be written, as a `Write` that wrote them at once would have. A killed process loses the
/// blocks still queued (at most [`QUEUED`] + 1 MiB more than the table's own buffer), which
/// `--resume` computes again.
pub struct BackgroundWriter<W: Write + Send + 'static> {
    mode: Mode<W>,
}

enum Mode<W: Write + Send + 'static> {
    /// Written where handed (one core).
    Inline(W),
    /// Written by the thread.
    Thread(Worker<W>),
    /// After `finish`, or after the thread stopped on an error (taken out of `Thread`).
    Done,
}

impl<W: Write + Send + 'static> BackgroundWriter<W> {
    /// Blocks for `out`: by a thread where the machine has more than one core
    /// ([`writes_in_background`]).
    pub fn new(out: W) -> Self {
        Self::with_thread(out, writes_in_background())
    }

    /// Blocks for `out`, by a thread of their own if `thread` and the thread can be started
    /// (else where handed: a process at its thread limit still writes its table).
    pub fn with_thread(out: W, thread: bool) -> Self {
        if !thread {
            return BackgroundWriter {
                mode: Mode::Inline(out),
            };
        }
        let (queue, pieces) = sync_channel::<Piece>(QUEUED);
        let (give_back, free) = sync_channel::<Block>(QUEUED + 2);
        // the writer reaches the thread once it runs, so that a thread that cannot be
        // started leaves it here
        let (hand_over, take) = sync_channel::<W>(1);
        let started = std::thread::Builder::new()
            .name("lunacam-csv-writer".into())
            .stack_size(256 << 10)
            .spawn(move || -> std::io::Result<W> {
                let mut out = take
                    .recv()
                    .map_err(|_| std::io::Error::other("the table's writer was not handed over"))?;
                for piece in pieces {
                    match piece {
                        Piece::Block(block, len) => {
                            out.write_all(&block[..len])?;
                            // the table takes it back for its next rows (a full return queue
                            // means the table holds enough: this one is freed)
                            let _ = give_back.try_send(block);
                        }
                        Piece::Bytes(bytes) => out.write_all(&bytes)?,
                    }
                }
                out.flush()?;
                Ok(out)
            });
        let Ok(thread) = started else {
            return BackgroundWriter {
                mode: Mode::Inline(out),
            };
        };
        match hand_over.send(out) {
            Ok(()) => BackgroundWriter {
                mode: Mode::Thread(Worker {
                    queue,
                    free,
                    thread,
                }),
            },
            // the thread ended before it took the writer (it cannot, but then: inline)
            Err(std::sync::mpsc::SendError(out)) => BackgroundWriter {
                mode: Mode::Inline(out),
            },
        }
    }

    /// Every byte handed written and flushed; the writer back, or the first error.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.flush_all()?;
        match std::mem::replace(&mut self.mode, Mode::Done) {
            Mode::Inline(w) => Ok(w),
            _ => Err(stopped()),
        }
    }

    /// Hand a piece to the thread; where the thread has stopped (on an error), its error.
    fn send(&mut self, piece: Piece) -> std::io::Result<()> {
        let Mode::Thread(worker) = &self.mode else {
            return Err(stopped());
        };
        if worker.queue.send(piece).is_ok() {
            return Ok(());
        }
        // the thread ended: it returned its write's error (or panicked)
        match std::mem::replace(&mut self.mode, Mode::Done) {
            Mode::Thread(worker) => join(worker).and(Err(stopped())),
            _ => Err(stopped()),
        }
    }
}

/// Whether [`BackgroundWriter::new`] writes by a thread of its own: where this process may
/// run on more than one core (`std::thread::available_parallelism`, which counts the cores
/// the process is allowed: under `taskset -c 0` one).
pub fn writes_in_background() -> bool {
    std::thread::available_parallelism().map_or(1, |n| n.get()) > 1
}

/// The error of a writer whose thread has already stopped and reported why.
fn stopped() -> std::io::Error {
    std::io::Error::other("the table's writer stopped after an earlier error")
}

/// Close the queue, wait for the thread, and return what it returned.
fn join<W: Write + Send + 'static>(worker: Worker<W>) -> std::io::Result<W> {
    let Worker { queue, thread, .. } = worker;
    drop(queue);
    thread
        .join()
        .unwrap_or_else(|_| Err(std::io::Error::other("the table's writer thread panicked")))
}

impl<W: Write + Send + 'static> Drop for BackgroundWriter<W> {
    fn drop(&mut self) {
        if let Mode::Thread(worker) = std::mem::replace(&mut self.mode, Mode::Done) {
            // the blocks handed are written, as a `Write` would have written them already;
            // an error here has no one to go to (the caller is unwinding from another)
            let _ = join(worker);
        }
    }
}

impl<W: Write + Send + 'static> BlockSink for BackgroundWriter<W> {
    fn put_block(&mut self, block: &mut Block, len: usize) -> std::io::Result<()> {
        let next = match &mut self.mode {
            Mode::Inline(w) => return w.write_all(&block[..len]),
            Mode::Thread(worker) => worker.free.try_recv().ok(),
            Mode::Done => return Err(stopped()),
        };
        // a block given back, else a new one (at most QUEUED + 3 are ever made: the queue
        // holds QUEUED, the thread one, the table the full one and the new one while `send`
        // waits for room)
        let mut next = next.unwrap_or_else(super::table::new_block);
        std::mem::swap(block, &mut next);
        self.send(Piece::Block(next, len))
    }

    fn put_bytes(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        match &mut self.mode {
            Mode::Inline(w) => w.write_all(bytes),
            Mode::Thread(_) => self.send(Piece::Bytes(bytes.to_vec())),
            Mode::Done => Err(stopped()),
        }
    }

    /// Every byte handed written and flushed: the thread is waited for, and what comes
    /// after (if anything) is written where handed.
    fn flush_all(&mut self) -> std::io::Result<()> {
        match std::mem::replace(&mut self.mode, Mode::Done) {
            Mode::Inline(mut w) => {
                let r = w.flush();
                self.mode = Mode::Inline(w);
                r
            }
            Mode::Thread(worker) => {
                self.mode = Mode::Inline(join(worker)?);
                Ok(())
            }
            Mode::Done => Err(stopped()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::table::Table;
    use super::*;
    use std::sync::{Arc, Mutex};

    /// A writer into shared bytes that fails (once it has taken `fail_after` bytes) with
    /// "No space left on device", and can be told to panic instead.
    #[derive(Clone)]
    struct Shared {
        bytes: Arc<Mutex<Vec<u8>>>,
        fail_after: usize,
        panic: bool,
        /// How long each write takes (a slow disk).
        delay: std::time::Duration,
    }

    impl Shared {
        fn new(fail_after: usize) -> Shared {
            Shared {
                bytes: Arc::default(),
                fail_after,
                panic: false,
                delay: std::time::Duration::ZERO,
            }
        }
        fn taken(&self) -> Vec<u8> {
            self.bytes.lock().unwrap().clone()
        }
    }

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            std::thread::sleep(self.delay);
            let mut b = self.bytes.lock().unwrap();
            if b.len() + buf.len() > self.fail_after {
                if self.panic {
                    panic!("a writer that panics");
                }
                let n = self.fail_after - b.len();
                b.extend_from_slice(&buf[..n]);
                if n == 0 {
                    return Err(std::io::Error::from(std::io::ErrorKind::StorageFull));
                }
                return Ok(n);
            }
            b.extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// Rows of every kind, 14 MB in all (a dozen blocks, more than the queue and the blocks
    /// given back), with a field longer than a block in the middle.
    fn write_rows<W: BlockSink>(t: &mut Table<W>) -> std::io::Result<()> {
        let long = "x".repeat((1 << 20) + 12_345);
        for i in 0..250_000u64 {
            t.u64(i)?;
            t.f64(i as f64 * 0.1)?;
            t.f64(1.0 / (i as f64 + 3.0))?;
            t.str(if i == 70_000 { &long } else { "falloff" })?;
            t.f64((i % 7) as f64)?;
            t.end_row()?;
        }
        Ok(())
    }

    #[test]
    fn the_bytes_are_those_of_a_plain_writer_with_and_without_the_thread() {
        let mut plain = Table::append(Vec::new());
        write_rows(&mut plain).unwrap();
        let want = plain.finish().unwrap();
        assert!(want.len() > 12 << 20, "{} bytes", want.len());
        for thread in [true, false] {
            let out = Shared::new(usize::MAX);
            let mut t = Table::append(BackgroundWriter::with_thread(out.clone(), thread));
            write_rows(&mut t).unwrap();
            t.finish().unwrap().finish().unwrap();
            assert!(out.taken() == want, "thread {thread}: the bytes differ");
        }
    }

    #[test]
    fn the_files_error_is_returned_and_nothing_after_it_is_written() {
        // the writer fails 5 MB in: the table's later writes or its finish return the
        // writer's own error (what `lunacam run` reports: "No space left on device")
        for thread in [true, false] {
            let out = Shared::new(5 << 20);
            let mut t = Table::append(BackgroundWriter::with_thread(out.clone(), thread));
            let err = write_rows(&mut t)
                .and_then(|_| t.finish().map(drop))
                .expect_err("a full disk is an error");
            assert_eq!(
                err.kind(),
                std::io::ErrorKind::StorageFull,
                "thread {thread}"
            );
            assert_eq!(out.taken().len(), 5 << 20, "thread {thread}");
        }
    }

    #[test]
    fn a_panicking_writer_is_an_error_not_a_panic() {
        let mut out = Shared::new(3 << 20);
        out.panic = true;
        let mut t = Table::append(BackgroundWriter::with_thread(out, true));
        let err = write_rows(&mut t)
            .and_then(|_| t.finish().map(drop))
            .expect_err("a writer that panicked is an error");
        assert!(err.to_string().contains("panicked"), "{err}");
    }

    #[test]
    fn dropped_unfinished_it_writes_the_blocks_it_was_handed() {
        // as a plain writer would have: every block the table handed on is in the file, only
        // the table's own last buffer is lost (on a slow disk: blocks are still queued when
        // the table is dropped)
        let mut out = Shared::new(usize::MAX);
        out.delay = std::time::Duration::from_millis(20);
        let mut t = Table::append(BackgroundWriter::with_thread(out.clone(), true));
        write_rows(&mut t).unwrap();
        drop(t);
        let got = out.taken();
        let mut plain = Table::append(Shared::new(usize::MAX));
        write_rows(&mut plain).unwrap();
        let plain_written = plain_bytes(&plain);
        assert!(!plain_written.is_empty());
        assert!(got == plain_written, "the handed blocks were all written");
    }

    /// What a plain writer under `t` has been handed so far.
    fn plain_bytes(t: &Table<Shared>) -> Vec<u8> {
        t.writer().taken()
    }
}
