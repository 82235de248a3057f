/* The proxy's forwarding loop for one connection pair, in C, on a thread of its own that never holds the GIL.
 *
 * Why: forwarding from the event loop (a Python callback per read) added ~1.2x socat's median latency, and every
 * piece of Python work in the process (the taps' turns, the senders' packing) could stand between a read and its
 * write; on 2 cores that was the p99 (docs/proxy.md). Here a read is written to the other socket at once, with no
 * Python in between; only then is a copy of it queued (under a mutex, stamped while holding it) for the event
 * loop, which takes the queue on its own turns (`take`). The loop of analyzer/proxy/server.py stays the one
 * place that knows connections, events and taps; this file knows sockets and bytes.
 *
 * Semantics are the asyncio path's (server.py `_Side`/`_Pair`): bytes are never altered, reordered, held or
 * dropped; a direction's bytes wait in a buffer only while the destination's socket is full, and reading its
 * source stops above HIGH_WATER (backpressure as without a proxy); EOF becomes SHUT_WR on the other socket once
 * its buffered bytes are out; a reset or error on one socket resets the other (SO_LINGER 0); both directions
 * ended closes the pair. The copy queued for the loop is bounded (`limit` bytes): beyond it copies are dropped
 * and counted (never the forwarding), and after a drop the copy resumes at the next line end, so that what the
 * taps get is whole lines with a gap record (kind LOST: bytes and line ends lost) between.
 *
 * Built on POSIX (poll, pthreads); Windows and builds without a C compiler use the asyncio path.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <stdint.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define HIGH_WATER (256 * 1024)
#define READ_SIZE (64 * 1024)
#define BUF_SIZE (HIGH_WATER + READ_SIZE)

enum { KIND_DATA = 0, KIND_END = 1, KIND_ERROR = 2, KIND_LOST = 3 };

typedef struct entry {
    struct entry *next;
    int64_t t_ns;
    int kind;
    int direction; /* 0: read from the client, 1: read from the controller */
    int64_t value; /* KIND_ERROR: errno; KIND_LOST: line ends lost */
    int64_t since; /* KIND_LOST: when the first lost byte was read */
    size_t len;    /* KIND_DATA: bytes; KIND_LOST: bytes lost */
    char data[];
} entry;

typedef struct {
    int src, dst;
    char *buf;
    size_t len; /* bytes read, not yet written */
    int eof;    /* the source sent FIN */
    int shut;   /* SHUT_WR done on dst */
    int dropping;   /* the copy for the loop is dropping (queue full) */
    int resync;     /* after a drop: skip the copy up to the next line end */
    uint64_t lost_bytes, lost_lines;
    int64_t lost_since;
} direction_state;

typedef struct {
    PyObject_HEAD
    pthread_mutex_t mu;
    entry *head, *tail;
    size_t queued, limit;
    int64_t last_activity_ns; /* CLOCK_MONOTONIC */
    size_t unsent;
    int fd[2];    /* client, upstream; owned from run() on, closed when it returns */
    int ctl[2];   /* a pipe: the loop writes 'c' (close both, after flushing) or 'r' (reset both) */
    int started;
    char *initial;        /* bytes the client sent before the relay took over (the event loop had read them) */
    size_t initial_len;
} Relay;

static int64_t now_ns(clockid_t clock) {
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

/* Queue an entry for the loop; `t_ns` is stamped under the mutex, so that an entry queued after the loop looked
 * at the queue carries a later time than that look (Proxy.settled_ns relies on it). */
static void push(Relay *r, int kind, int direction, int64_t value, int64_t since, const char *data, size_t len) {
    entry *e = malloc(sizeof(entry) + (kind == KIND_DATA ? len : 0));
    if (e == NULL) return; /* out of memory: the copy is lost, forwarding goes on */
    e->next = NULL;
    e->kind = kind;
    e->direction = direction;
    e->value = value;
    e->since = since;
    e->len = len;
    if (kind == KIND_DATA) memcpy(e->data, data, len);
    pthread_mutex_lock(&r->mu);
    e->t_ns = now_ns(CLOCK_REALTIME);
    if (r->tail) r->tail->next = e; else r->head = e;
    r->tail = e;
    if (kind == KIND_DATA) r->queued += len;
    pthread_mutex_unlock(&r->mu);
}

static uint64_t count_line_ends(const char *p, size_t n) {
    uint64_t c = 0;
    const char *end = p + n;
    while (p < end && (p = memchr(p, '\n', (size_t)(end - p))) != NULL) { c++; p++; }
    return c;
}

/* The gap record of what `ds` counted lost, queued before what follows; the count starts again. */
static void push_gap(Relay *r, direction_state *ds, int d) {
    push(r, KIND_LOST, d, (int64_t)ds->lost_lines, ds->lost_since, NULL, ds->lost_bytes);
    ds->dropping = ds->resync = 0;
    ds->lost_bytes = ds->lost_lines = 0;
}

/* The copy of `n` bytes just forwarded in direction `d`: queued, or counted lost while the queue is full. */
static void copy_for_loop(Relay *r, direction_state *ds, int d, const char *p, size_t n) {
    pthread_mutex_lock(&r->mu);
    int full = r->queued + n > r->limit;
    pthread_mutex_unlock(&r->mu);
    if (!full && ds->resync) { /* the rest of the line the drop cut into is lost too */
        const char *nl = memchr(p, '\n', n);
        size_t skip = nl ? (size_t)(nl - p) + 1 : n;
        ds->lost_bytes += skip;
        ds->lost_lines += nl ? 1 : 0;
        p += skip;
        n -= skip;
        if (nl) ds->resync = 0;
        if (n == 0) return;
    }
    if (full) {
        if (!ds->dropping) { ds->dropping = 1; ds->lost_since = now_ns(CLOCK_REALTIME); }
        ds->lost_bytes += n;
        ds->lost_lines += count_line_ends(p, n);
        ds->resync = n == 0 || p[n - 1] != '\n';
        return;
    }
    if (ds->dropping && !ds->resync) push_gap(r, ds, d); /* room again, at a line end */
    push(r, KIND_DATA, d, 0, 0, p, n);
}

/* The direction ended: the gap of what is still counted, if any (a cut line that never ended is one more lost). */
static void flush_lost(Relay *r, direction_state *ds, int d) {
    if (ds->dropping || ds->lost_bytes) {
        if (ds->resync) ds->lost_lines++;
        push_gap(r, ds, d);
    }
}

/* Send what the socket takes of p[0, n): the bytes sent; *err is the errno of a failed send (else unchanged). */
static size_t send_some(int fd, const char *p, size_t n, int *err) {
    size_t sent = 0;
    while (sent < n) {
        ssize_t w = send(fd, p + sent, n - sent, MSG_NOSIGNAL);
        if (w < 0) {
            if (errno == EINTR) continue;
            if (errno != EAGAIN && errno != EWOULDBLOCK) *err = errno;
            break;
        }
        sent += (size_t)w;
    }
    return sent;
}

/* Write what `ds` holds to its destination; 0, or the errno of a failed send. */
static int send_pending(direction_state *ds) {
    int err = 0;
    size_t sent = send_some(ds->dst, ds->buf, ds->len, &err);
    if (sent < ds->len) memmove(ds->buf, ds->buf + sent, ds->len - sent);
    ds->len -= sent;
    return err;
}

static void reset_socket(int fd) {
    struct linger lg = {1, 0};
    setsockopt(fd, SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
}

static int socket_error(int fd) {
    int err = 0;
    socklen_t len = sizeof err;
    if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) < 0) return errno;
    return err;
}

/* The loop, until both directions ended, the loop asked it to close or reset, or a socket failed (said by a
 * KIND_ERROR entry). */
static void relay_loop(Relay *r) {
    direction_state ds[2];
    memset(ds, 0, sizeof ds);
    ds[0].src = r->fd[0]; ds[0].dst = r->fd[1];
    ds[1].src = r->fd[1]; ds[1].dst = r->fd[0];
    ds[0].buf = malloc(BUF_SIZE + r->initial_len);
    ds[1].buf = malloc(BUF_SIZE);
    int failed = -1, err = 0, closing = 0, hup[2] = {0, 0};
    char rbuf[READ_SIZE];
    if (ds[0].buf == NULL || ds[1].buf == NULL) { failed = 0; err = ENOMEM; goto out; }
    if (r->initial_len) { /* first out, before anything read here */
        memcpy(ds[0].buf, r->initial, r->initial_len);
        ds[0].len = r->initial_len;
    }
    for (;;) {
        for (int d = 0; d < 2; d++) {
            if (ds[d].eof && ds[d].len == 0 && !ds[d].shut) {
                shutdown(ds[d].dst, SHUT_WR); /* the original sender's FIN, after its bytes */
                ds[d].shut = 1;
            }
        }
        if (ds[0].shut && ds[1].shut) break;
        if (closing && ds[0].len == 0 && ds[1].len == 0) break;
        struct pollfd p[3];
        for (int s = 0; s < 2; s++) { /* socket s is the source of direction s and the destination of 1 - s */
            short ev = 0;
            if (!closing && !ds[s].eof && ds[s].len < HIGH_WATER) ev |= POLLIN;
            if (ds[1 - s].len > 0) ev |= POLLOUT;
            p[s].fd = hup[s] && ev == 0 ? -1 : r->fd[s]; /* a hung-up socket we want nothing of would spin poll */
            p[s].events = ev;
            p[s].revents = 0;
        }
        p[2].fd = r->ctl[0]; p[2].events = POLLIN; p[2].revents = 0;
        int rc = poll(p, 3, -1);
        if (rc < 0) {
            if (errno == EINTR) continue;
            failed = 0; err = errno; goto out;
        }
        if (p[2].revents) {
            char c = 0;
            if (read(r->ctl[0], &c, 1) == 1 && c == 'r') {
                reset_socket(r->fd[0]); reset_socket(r->fd[1]);
                goto out;
            }
            closing = 1;
        }
        for (int s = 0; s < 2; s++) {
            short re = p[s].revents;
            if (!re) continue;
            if (re & POLLNVAL) { failed = s; err = EBADF; goto out; } /* not ours to poll: would spin */
            direction_state *in = &ds[s], *out_dir = &ds[1 - s];
            if ((re & POLLOUT) && out_dir->len > 0) {
                int e = send_pending(out_dir);
                if (e) { failed = s; err = e; goto out; }  /* socket s failed as a destination */
            }
            if ((re & (POLLIN | POLLHUP | POLLERR)) && (p[s].events & POLLIN)) {
                ssize_t n = recv(in->src, rbuf, READ_SIZE, 0);
                if (n > 0) {
                    int e = 0; /* forward at once, unless bytes already wait; only what the socket does not take waits */
                    size_t sent = in->len == 0 ? send_some(in->dst, rbuf, (size_t)n, &e) : 0;
                    if (e) { failed = 1 - s; err = e; }
                    if (failed < 0 && sent < (size_t)n) {
                        memcpy(in->buf + in->len, rbuf + sent, (size_t)n - sent);
                        in->len += (size_t)n - sent;
                    }
                    copy_for_loop(r, in, s, rbuf, (size_t)n);
                    if (failed >= 0) goto out;
                } else if (n == 0) {
                    in->eof = 1;
                    flush_lost(r, in, s);
                    push(r, KIND_END, s, 0, 0, NULL, 0);
                } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
                    failed = s; err = errno; goto out;
                }
            } else if (re & POLLERR) {
                int e = socket_error(r->fd[s]);
                if (e) { failed = s; err = e; goto out; }
                hup[s] = 1;
            } else if (re & POLLHUP) {
                hup[s] = 1; /* both ways closed: what is still to send to it will fail and say why */
            }
        }
        pthread_mutex_lock(&r->mu);
        r->last_activity_ns = now_ns(CLOCK_MONOTONIC);
        r->unsent = ds[0].len + ds[1].len;
        pthread_mutex_unlock(&r->mu);
    }
out:
    for (int d = 0; d < 2; d++) flush_lost(r, &ds[d], d);
    if (failed >= 0) {
        reset_socket(r->fd[1 - failed]); /* a reset is passed on as a reset */
        push(r, KIND_ERROR, failed, err, 0, NULL, 0);
    }
    free(ds[0].buf);
    free(ds[1].buf);
}

/* -- the Python type --------------------------------------------------------------------------------------- */

static PyObject *Relay_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"client_fd", "upstream_fd", "limit", "initial", NULL};
    int cfd, ufd;
    Py_ssize_t limit;
    Py_buffer initial = {0};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "iin|y*", kwlist, &cfd, &ufd, &limit, &initial)) return NULL;
    Relay *r = (Relay *)type->tp_alloc(type, 0);
    if (r == NULL) { PyBuffer_Release(&initial); return NULL; }
    r->fd[0] = cfd;  /* owned from here on: the dealloc closes them if the relay never runs */
    r->fd[1] = ufd;
    r->ctl[0] = r->ctl[1] = -1;
    pthread_mutex_init(&r->mu, NULL);
    if (initial.len > 0) {
        r->initial = malloc((size_t)initial.len);
        if (r->initial == NULL) { PyBuffer_Release(&initial); Py_DECREF(r); return PyErr_NoMemory(); }
        memcpy(r->initial, initial.buf, (size_t)initial.len);
        r->initial_len = (size_t)initial.len;
    }
    PyBuffer_Release(&initial);
    r->limit = limit > 0 ? (size_t)limit : 0;
    r->last_activity_ns = now_ns(CLOCK_MONOTONIC);
    if (pipe(r->ctl) < 0) {
        PyErr_SetFromErrno(PyExc_OSError);
        Py_DECREF(r);
        return NULL;
    }
    for (int i = 0; i < 2; i++) fcntl(r->ctl[i], F_SETFD, FD_CLOEXEC);
    fcntl(r->ctl[1], F_SETFL, fcntl(r->ctl[1], F_GETFL) | O_NONBLOCK);
    return (PyObject *)r;
}

static void Relay_dealloc(Relay *r) {
    entry *e = r->head;
    while (e) { entry *n = e->next; free(e); e = n; }
    if (!r->started) {
        for (int i = 0; i < 2; i++) if (r->fd[i] >= 0) close(r->fd[i]);
    }
    for (int i = 0; i < 2; i++) if (r->ctl[i] >= 0) close(r->ctl[i]);
    free(r->initial);
    pthread_mutex_destroy(&r->mu);
    Py_TYPE(r)->tp_free((PyObject *)r);
}

static PyObject *Relay_run(Relay *r, PyObject *Py_UNUSED(ignored)) {
    if (r->started) {
        PyErr_SetString(PyExc_RuntimeError, "a relay runs once");
        return NULL;
    }
    r->started = 1;
    Py_BEGIN_ALLOW_THREADS
    for (int i = 0; i < 2; i++) fcntl(r->fd[i], F_SETFL, fcntl(r->fd[i], F_GETFL) | O_NONBLOCK);
    relay_loop(r);
    close(r->fd[0]);
    close(r->fd[1]);
    Py_END_ALLOW_THREADS
    Py_RETURN_NONE;
}

static PyObject *Relay_take(Relay *r, PyObject *Py_UNUSED(ignored)) {
    pthread_mutex_lock(&r->mu);
    entry *e = r->head;
    r->head = r->tail = NULL;
    r->queued = 0;
    pthread_mutex_unlock(&r->mu);
    PyObject *out = PyList_New(0);
    if (out == NULL) goto fail;
    while (e) {
        PyObject *payload;
        switch (e->kind) {
        case KIND_DATA: payload = PyBytes_FromStringAndSize(e->data, (Py_ssize_t)e->len); break;
        case KIND_ERROR: payload = PyLong_FromLongLong(e->value); break;
        case KIND_LOST:
            payload = Py_BuildValue("(LnL)", (long long)e->value, (Py_ssize_t)e->len, (long long)e->since);
            break;
        default: payload = Py_NewRef(Py_None);
        }
        PyObject *item = payload ? Py_BuildValue("(iiLN)", e->kind, e->direction, (long long)e->t_ns, payload) : NULL;
        if (item == NULL || PyList_Append(out, item) < 0) { Py_XDECREF(item); goto fail; }
        Py_DECREF(item);
        entry *n = e->next;
        free(e);
        e = n;
    }
    return out;
fail:
    while (e) { entry *n = e->next; free(e); e = n; }
    Py_XDECREF(out);
    return NULL;
}

static PyObject *Relay_oldest_ns(Relay *r, PyObject *Py_UNUSED(ignored)) {
    pthread_mutex_lock(&r->mu);
    long long t = r->head ? (long long)r->head->t_ns : 0;
    pthread_mutex_unlock(&r->mu);
    return PyLong_FromLongLong(t);
}

static PyObject *Relay_state(Relay *r, PyObject *Py_UNUSED(ignored)) {
    pthread_mutex_lock(&r->mu);
    long long t = (long long)r->last_activity_ns;
    Py_ssize_t unsent = (Py_ssize_t)r->unsent;
    pthread_mutex_unlock(&r->mu);
    return Py_BuildValue("(Ln)", t, unsent);
}

static PyObject *Relay_close(Relay *r, PyObject *args) {
    int reset = 0;
    if (!PyArg_ParseTuple(args, "|p", &reset)) return NULL;
    char c = reset ? 'r' : 'c';
    if (r->ctl[1] >= 0 && write(r->ctl[1], &c, 1) < 0 && errno != EAGAIN) return PyErr_SetFromErrno(PyExc_OSError);
    Py_RETURN_NONE;
}

static PyMethodDef Relay_methods[] = {
    {"run", (PyCFunction)Relay_run, METH_NOARGS,
     "Forward both ways until the pair ends (the GIL released); what happened is in the entries `take` returns."},
    {"take", (PyCFunction)Relay_take, METH_NOARGS,
     "What was forwarded since the last take: [(kind, direction, time_ns, payload)], oldest first."},
    {"oldest_ns", (PyCFunction)Relay_oldest_ns, METH_NOARGS, "The time of the oldest entry not taken, or 0."},
    {"state", (PyCFunction)Relay_state, METH_NOARGS, "(last activity, monotonic ns; bytes waiting to be sent)."},
    {"close", (PyCFunction)Relay_close, METH_VARARGS,
     "Ask the loop to close both sockets after flushing (or, reset=True, to reset both) and return."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject RelayType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "analyzer.proxy._relay.Relay",
    .tp_basicsize = sizeof(Relay),
    .tp_dealloc = (destructor)Relay_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "One connection pair's forwarding loop (see the module's C source for why and how).",
    .tp_methods = Relay_methods,
    .tp_new = Relay_new,
};

static struct PyModuleDef relay_module = {
    PyModuleDef_HEAD_INIT, "_relay", "The proxy's forwarding loop in C (analyzer/proxy/_relay.c).", -1, NULL,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__relay(void) {
    if (PyType_Ready(&RelayType) < 0) return NULL;
    PyObject *m = PyModule_Create(&relay_module);
    if (m == NULL) return NULL;
    Py_INCREF(&RelayType);
    if (PyModule_AddObject(m, "Relay", (PyObject *)&RelayType) < 0) { Py_DECREF(&RelayType); Py_DECREF(m); return NULL; }
    PyModule_AddIntConstant(m, "DATA", KIND_DATA);
    PyModule_AddIntConstant(m, "END", KIND_END);
    PyModule_AddIntConstant(m, "ERROR", KIND_ERROR);
    PyModule_AddIntConstant(m, "LOST", KIND_LOST);
    return m;
}
