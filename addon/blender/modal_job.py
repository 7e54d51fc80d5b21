"""Runs an operator's long work without blocking Blender's UI: the one helper behind Reconstruct,
Generate and Pile.

An operator mixes in :class:`JobOperator` and defines

- ``job(context)``: gathers what the work needs from bpy (raising an error for the user if the
  input cannot be used) and returns the work, a generator (below). Nothing is added to the
  scene here.
- ``job_done(context, value)``: puts the work's result into the scene, reports, and returns
  ``{'FINISHED'}``. It runs on the main thread, only after the work has succeeded.

and gets ``execute()``, ``invoke()`` and ``modal()``:

- invoke() with a window runs the work modally: a timer advances it, the status bar and the
  progress indicator show how far it is, Esc cancels.
- execute(), and invoke() without a window (``blender -b``, the bpy module, where timers never
  fire), runs the same work synchronously.
- execute() from the Adjust Last Operation panel (a redo) in a window runs the work modally
  as well: Blender's redo can only call execute(), so the redo leaves the scene as undone and
  starts the operator again, invoked with the panel's values, as soon as the redo has returned.
  A run of the same operator still going is cancelled first. This is what lets Step Mode and a
  long run work from the redo panel without freezing the UI.
- A failure or a cancel reports once and returns ``{'CANCELLED'}``: an exception of the
  operator's ``user_errors()`` as ``str(e)``, a cancel as a WARNING, anything else as "<label>
  failed, scene unchanged: ..." with its traceback on the console. The scene is unchanged
  because job_done() has not run and the work closes cleanly (below).

**The work** is a generator that the helper resumes on the main thread. What it yields says
what it waits for, so both kinds of job have one interface:

- a fraction in [0, 1], or ``(fraction, message)``: it did a slice of main-thread work and gives
  the UI its turn. Pile steps the rigid-body simulation like this: bpy is not thread-safe, so
  work that touches bpy cannot leave the main thread.
- ``value = yield from in_thread(fn)``: ``fn(progress)`` runs in a worker thread and the
  generator resumes with its return value (its exception is raised at the ``yield from``).
  fn must not touch bpy; the core's native calls release the GIL, so the UI stays live.
  ``progress(fraction, message)`` records the progress and returns False once Esc was pressed,
  which makes the core stop at its next progress call. A job that is one native call is just
  ``return in_thread(lambda progress: core.f(..., progress))``.
- ``value = yield from wait_for_key(keys, status)``: waits until one of ``keys`` (event type ->
  value) is pressed, showing ``status``; Reconstruct's step mode. Only in the modal run: an
  operator whose work waits for keys refuses execute() itself.

Its return value goes to job_done(). Esc closes the generator (at once, or when the running
call has stopped); a work that changed the scene undoes that in a ``finally`` or on
GeneratorExit (Pile's job restores its snapshot, step mode removes its candidate).
"""
import threading
import time
import traceback

import bpy

from .. import core
from .errors import error_text, user_error_types
from .preferences import apply_threads

#: Seconds of main-thread work per timer event before the UI gets its turn, at least ...
SLICE = 0.05
#: ... and at least this many times what the UI took between two events. Pile's frame_set
#: makes Blender redraw the whole window once per event, and in a software-rendered window
#: (Mesa llvmpipe) that took 0.5 s on an idle machine and 4-7 s on a loaded one, far longer
#: than a simulated frame: a slice 1.5 times the redraw keeps the run under 1.7 times its
#: headless time ...
SLICE_PER_UI = 1.5
#: ... but at most this long, so the viewport still updates and Esc is seen.
MAX_SLICE = 4.0
#: Timer interval while main-thread work is pending: resume as soon as the UI has drawn.
MAIN_THREAD_TICK = 0.001
#: Timer interval while a worker thread runs or a key is awaited: a faster timer would keep
#: Blender's event loop from sleeping, taking a core from the worker.
WAIT_TICK = 0.1


class _Call:
    """A request to run fn(progress) in a worker thread."""

    def __init__(self, fn):
        self.fn = fn
        self.value = self.error = None
        self._thread = None

    def start(self, progress):
        def run():
            try:
                self.value = self.fn(progress)
            except BaseException as e:  # handed to the main thread
                self.error = e

        self._thread = threading.Thread(target=run, name="infermod job", daemon=True)
        self._thread.start()

    def running(self):
        return self._thread.is_alive()


class _KeyWait:
    """A request to wait for one of the keys."""

    def __init__(self, keys, status):
        self.keys, self.status = dict(keys), status


def in_thread(fn):
    """Work that runs ``fn(progress)`` in a worker thread and returns its value (see the module
    docstring); ``yield from`` it inside a longer work."""
    return (yield _Call(fn))


def wait_for_key(keys, status):
    """Work that waits for one of ``keys`` ({event type: value}) and returns its value."""
    return (yield _KeyWait(keys, status))


def _progress_of(item):
    fraction, message = item if isinstance(item, tuple) else (item, "")
    return min(max(float(fraction), 0.0), 1.0), str(message)


def run_now(work, progress):
    """Runs the work to its end in the calling thread and returns its value; calls run here too.
    progress(fraction, message) is told how far it is (and never cancels)."""
    value = error = None
    while True:
        try:
            item = work.throw(error) if error is not None else work.send(value)
        except StopIteration as stop:
            return stop.value
        value = error = None
        if isinstance(item, _Call):
            try:
                value = item.fn(progress)
            except Exception as e:  # raised at the work's yield, as in the modal run
                error = e
        elif isinstance(item, _KeyWait):
            error = RuntimeError("waiting for a key press needs Blender's window (%s)" % item.status)
        else:
            progress(*_progress_of(item))


class _Runner:
    """Advances a work from a modal operator's events, on the main thread."""

    def __init__(self, work):
        self._work = work
        self._call = None  # the _Call running in a worker thread
        self._keys = None  # the _KeyWait awaiting a key
        self._cancel = False
        self.fraction, self.message = 0.0, ""
        self.finished = False  # the work has returned; value is its return value
        self.cancelled = False  # Esc: the work has been closed
        self.value = None

    # --- what the operator asks ------------------------------------------------------------

    def start(self):
        """Runs the work to its first request (or its end)."""
        self._resume()

    def tick(self, deadline):
        """A timer event: takes a finished call's result, then runs main-thread work until deadline."""
        while not (self.finished or self.cancelled or self._keys is not None):
            if self._call is not None:
                if self._call.running():
                    return
                call, self._call = self._call, None
                if self._cancel:
                    self._close()
                    return
                self._resume(call.value, call.error)
            else:
                self._resume()
            if time.perf_counter() >= deadline:
                return

    def press(self, key):
        """A key press: resumes a work awaiting this key and returns True; else False."""
        if self._keys is None or key not in self._keys.keys:
            return False
        value, self._keys = self._keys.keys[key], None
        self._resume(value)
        return True

    def cancel(self):
        """Esc: a running call is asked to stop and the work is closed when it has; any other
        work is closed now."""
        self._cancel = True
        if self._call is None:
            self._close()

    @property
    def cancelling(self):
        return self._cancel and not self.cancelled

    @property
    def on_main_thread(self):
        """True while main-thread work is pending (the timer should come again soon)."""
        return self._call is None and self._keys is None and not (self.finished or self.cancelled)

    @property
    def key_status(self):
        """The status text of the key wait in progress, or None."""
        return None if self._keys is None else self._keys.status

    # --- internals --------------------------------------------------------------------------

    def _progress(self, fraction, message=""):
        """The progress callback a call gets (in the worker thread: no bpy here)."""
        self.fraction, self.message = min(max(float(fraction), 0.0), 1.0), str(message)
        return not self._cancel

    def _resume(self, value=None, error=None):
        try:
            item = self._work.throw(error) if error is not None else self._work.send(value)
        except StopIteration as stop:
            self.finished, self.value = True, stop.value
            return
        if isinstance(item, _Call):
            self._call = item
            item.start(self._progress)
        elif isinstance(item, _KeyWait):
            self._keys = item
        else:
            self.fraction, self.message = _progress_of(item)

    def _close(self):
        self.cancelled = True
        self._keys = None
        self._work.close()


#: The modal run of each operator (bl_idname -> _Runner) while it goes on, so that a redo can
#: cancel it before it starts the next.
_modal_runs = {}

#: Property types a redo hands on to the operator it invokes.
_PLAIN_TYPES = {'BOOLEAN', 'INT', 'FLOAT', 'STRING', 'ENUM'}


def redo_in_window(op, context):
    """True for a run of op from the Adjust Last Operation panel of a window."""
    # options.is_repeat is the Adjust Last Operation panel's run; Operator.is_repeat() is only
    # "the last operator was of this type". Tests drive execute() with stand-in operators.
    options = getattr(op, "options", None)
    return bool(getattr(options, "is_repeat", False)) and context.window is not None and not bpy.app.background


def _operator_call(idname):
    """bpy.ops' callable for an operator's bl_idname, "infermod.reconstruct" or
    "INFERMOD_OT_reconstruct"."""
    group, _, name = idname.partition("_OT_") if "_OT_" in idname else idname.partition(".")
    return getattr(getattr(bpy.ops, group.lower()), name)


def _property_values(op):
    """The operator's settable properties as keyword arguments for bpy.ops."""
    values, props = {}, op.properties
    for prop in props.bl_rna.properties:
        if prop.identifier.startswith(("rna_", "bl_")) or prop.is_readonly or prop.type not in _PLAIN_TYPES:
            continue
        value = getattr(props, prop.identifier)
        if getattr(prop, "is_array", False):
            value = tuple(value)
        elif prop.type == 'ENUM' and getattr(prop, "is_enum_flag", False):
            value = set(value)
        values[prop.identifier] = value
    return values


def _is_cancel(e):
    try:
        return isinstance(e, core.Cancelled)
    except core.NativeModuleError:  # no native module, so nothing it raised
        return False


class JobOperator:
    """execute(), invoke() and modal() around ``job()`` and ``job_done()`` (module docstring).
    Mix in before bpy.types.Operator."""

    _runner = None
    _timer = None
    _timer_step = None
    _shown = None
    _tick_end = None  # when the last main-thread slice ended (perf_counter)

    def job(self, context):
        raise NotImplementedError

    def job_done(self, context, value):
        raise NotImplementedError

    def user_errors(self):
        """The exceptions that mean "this input cannot be used", reported as they are."""
        return user_error_types()

    # --- synchronous ------------------------------------------------------------------------

    def execute(self, context):
        if redo_in_window(self, context):
            return self._invoke_after_redo(context)
        apply_threads()
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        try:
            value = run_now(self.job(context), lambda fraction, _message="": wm.progress_update(int(1000 * fraction)))
            return self.job_done(context, value)
        except Exception as e:
            return self._failed(e)
        finally:
            wm.progress_end()

    # --- a redo, run modally ----------------------------------------------------------------

    def _invoke_after_redo(self, context):
        win = context.window
        area = context.area if context.area is not None and context.area.type == 'VIEW_3D' else None
        area = area or next((a for a in win.screen.areas if a.type == 'VIEW_3D'), None) or context.area
        region = next((r for r in area.regions if r.type == 'WINDOW'), None) if area is not None else None
        values = _property_values(self)
        operator = _operator_call(type(self).bl_idname)
        running = _modal_runs.get(type(self).bl_idname)
        if running is not None:
            running.cancel()

        def start():
            with bpy.context.temp_override(window=win, area=area, region=region):
                operator('INVOKE_DEFAULT', **values)
            return None  # once

        bpy.app.timers.register(start, first_interval=0.0)
        return {'FINISHED'}

    # --- modal ------------------------------------------------------------------------------

    def invoke(self, context, event):
        if context.window is None or bpy.app.background:
            return self.execute(context)
        apply_threads()
        try:
            self._runner = _Runner(self.job(context))
            self._runner.start()
        except Exception as e:
            return self._failed(e)
        if self._runner.finished:
            return self._done(context)
        context.window_manager.progress_begin(0, 1000)
        context.window_manager.modal_handler_add(self)
        _modal_runs[type(self).bl_idname] = self._runner
        self._show(context)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        runner = self._runner
        try:
            if event.type == 'ESC' and event.value == 'PRESS':
                runner.cancel()
            elif event.type == 'TIMER':
                now = time.perf_counter()
                ui = now - self._tick_end if self._tick_end is not None else 0.0
                runner.tick(now + min(max(SLICE, SLICE_PER_UI * ui), MAX_SLICE))
                self._tick_end = time.perf_counter() if runner.on_main_thread else None
            elif not (event.value == 'PRESS' and runner.press(event.type)):
                return {'PASS_THROUGH'}
        except Exception as e:
            self._end(context)
            return self._failed(e)
        if runner.cancelled:
            self._end(context)
            return self._cancelled()
        if runner.finished:
            self._end(context)
            return self._done(context)
        self._show(context)
        return {'RUNNING_MODAL'}

    def _show(self, context):
        """Progress in the status bar and the progress indicator; the timer the work needs."""
        r = self._runner
        if r.key_status is not None:
            text = r.key_status
        elif r.cancelling:
            text = "%s: cancelling..." % self.bl_label
        else:
            done = "%d%%" % int(100 * r.fraction)
            text = "%s: %s, Esc cancels" % (self.bl_label, "%s (%s)" % (r.message, done) if r.message else done)
        wm = context.window_manager
        if text != self._shown:  # the status bar redraws on every call
            self._shown = text
            if context.workspace is not None:
                context.workspace.status_text_set(text)
        wm.progress_update(int(1000 * r.fraction))
        step = MAIN_THREAD_TICK if r.on_main_thread else WAIT_TICK
        if step != self._timer_step:
            if self._timer is not None:
                wm.event_timer_remove(self._timer)
            self._timer, self._timer_step = wm.event_timer_add(step, window=context.window), step

    def _end(self, context):
        if _modal_runs.get(type(self).bl_idname) is self._runner:
            del _modal_runs[type(self).bl_idname]
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = self._timer_step = None
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    # --- outcomes ---------------------------------------------------------------------------

    def _done(self, context):
        try:
            return self.job_done(context, self._runner.value)
        except Exception as e:
            return self._failed(e)

    def _cancelled(self):
        self.report({'WARNING'}, "%s cancelled, scene unchanged" % self.bl_label)
        return {'CANCELLED'}

    def _failed(self, e):
        if _is_cancel(e):
            return self._cancelled()
        if isinstance(e, self.user_errors()):
            self.report({'ERROR'}, error_text(e))
        else:
            traceback.print_exception(type(e), e, e.__traceback__)
            self.report({'ERROR'}, "%s failed, scene unchanged: %s" % (self.bl_label, error_text(e)))
        return {'CANCELLED'}
