// Patient tablet: the robot's body in a browser. It receives the robot protocol's
// commands over a WebSocket (say, show_options, clear_screen, listen, run_behavior,
// call_supervisor) and answers each with its terminal percept (done, answer,
// no_answer, failed); "I need help" sends the doctor_requested event.
"use strict";
(function () {
  const root = document.getElementById("tablet");
  const ui = JSON.parse(root.dataset.ui);
  const speechCap = parseFloat(root.dataset.speechCap || "20");
  const readingWpm = parseFloat(root.dataset.readingWpm || "130");
  const readingMinS = parseFloat(root.dataset.readingMinS || "2");
  const heartbeatS = parseFloat(root.dataset.heartbeat || "5");
  const stateLine = document.getElementById("state-line");
  const actText = document.getElementById("act-text");
  const optionsBox = document.getElementById("options");
  const openForm = document.getElementById("open-answer");
  const openInput = document.getElementById("open-input");
  const listening = document.getElementById("listening");
  const helpButton = document.getElementById("help");
  const mute = document.getElementById("mute");

  let socket = null;
  let ended = false;
  let currentListen = null;
  let listenTimer = null;
  let earlyAnswer = null;
  let shownOptions = [];
  let lang = root.dataset.lang || "en";

  // Browsers let a page speak only after the user touched it once: one tap turns the voice on.
  const enableVoice = document.getElementById("enable-voice");
  enableVoice.hidden = !("speechSynthesis" in window);
  enableVoice.addEventListener("click", function () {
    enableVoice.hidden = true;
    try {
      window.speechSynthesis.speak(new SpeechSynthesisUtterance(" "));
    } catch (error) { /* no voice: the text stays on screen */ }
  });

  mute.checked = window.localStorage.getItem("hriplan-mute") === "1";
  mute.addEventListener("change", function () {
    window.localStorage.setItem("hriplan-mute", mute.checked ? "1" : "0");
    if (mute.checked && window.speechSynthesis) window.speechSynthesis.cancel();
  });

  function send(message) {
    if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
  }

  function setState(text) { stateLine.textContent = text; }

  // How long a text must stay on screen to be read when no voice speaks it: by its
  // word count at a slow reader's pace, never less than a floor.
  function readingMs(text) {
    const words = (text || "").split(/\s+/).filter(function (w) { return w.length > 0; }).length;
    return Math.max(readingMinS, (words * 60) / readingWpm) * 1000;
  }

  // The installed voice for the language, or null (the browser then picks its default;
  // Chrome lists its voices only some time after the page loaded).
  function voiceFor(speechLang) {
    const voices = window.speechSynthesis.getVoices() || [];
    const prefix = (speechLang || lang).slice(0, 2);
    return voices.find(function (v) { return v.lang && v.lang.slice(0, 2) === prefix; }) || null;
  }

  // Resolves when the next act may replace this text: at the end of speech when a voice
  // speaks it; after its reading time when none does (Silent on, no speech synthesis, or
  // speech that fails at once, as in a browser without a voice). Speech that never ends
  // is bounded (an estimate from its length, at most the speech cap, never less than the
  // reading time; longer while the browser still says it is speaking).
  function speak(text, speechLang, rate) {
    return new Promise(function (resolve) {
      const started = Date.now();
      const reading = readingMs(text);
      let finished = false;
      function finish() { if (!finished) { finished = true; resolve(); } }
      function finishAfterReading() {
        window.setTimeout(finish, Math.max(0, reading - (Date.now() - started)));
      }
      if (!text || mute.checked || !("speechSynthesis" in window)) { finishAfterReading(); return; }
      function bound() {
        const speaking = window.speechSynthesis.speaking === true;
        if (speaking && Date.now() - started < speechCap * 1000) { window.setTimeout(bound, 200); return; }
        finish();
      }
      window.setTimeout(bound, Math.max(reading, Math.min(speechCap * 1000, 1500 + 80 * text.length)));
      try {
        const utterance = new SpeechSynthesisUtterance(text);
        utterance.lang = speechLang || lang;
        const voice = voiceFor(speechLang);
        if (voice) utterance.voice = voice;
        if (rate) utterance.rate = rate;
        utterance.onend = finish;
        utterance.onerror = finishAfterReading;
        window.speechSynthesis.cancel();
        window.speechSynthesis.speak(utterance);
      } catch (error) {
        finishAfterReading();
      }
    });
  }

  function stopListening() {
    if (listenTimer !== null) window.clearTimeout(listenTimer);
    listenTimer = null;
    currentListen = null;
    listening.hidden = true;
    optionsBox.querySelectorAll("button").forEach(function (b) { b.setAttribute("aria-pressed", "false"); });
  }

  function answer(value, raw, channel) {
    if (currentListen === null) {
      // Tapped while the question is still being read: keep it for the next listen.
      earlyAnswer = { value: value, raw: raw, channel: channel };
      setState(ui.answer_noted);
      return;
    }
    const listen = currentListen;
    stopListening();
    send({ type: "answer", command_id: listen.id, value: value, raw: raw, channel: channel });
    setState(ui.thanks);
    changeButton.disabled = false;
  }

  function renderOptions(options) {
    shownOptions = options || [];
    optionsBox.textContent = "";
    shownOptions.forEach(function (option, index) {
      const button = document.createElement("button");
      button.type = "button";
      button.className = "option";
      button.dataset.value = option.value;
      button.id = "option-" + index;
      button.textContent = option.text;
      button.addEventListener("click", function () { answer(option.value, option.text, "touch"); });
      optionsBox.appendChild(button);
    });
  }

  function clearScreen() {
    actText.textContent = "";
    renderOptions([]);
    openForm.hidden = true;
  }

  // The answer widget the server describes in the listen command (the page keeps no list
  // of its own): "buttons" (the command's options, in the session's language), "keypad"
  // (a number within low..high), "clock" (a time of day), "text" (free text), "observe"
  // (the person beside the patient taps what a sensor would detect).
  function renderWidget(command) {
    const hasOptions = command.options && command.options.length > 0;
    const widget = command.widget || (hasOptions ? "buttons" : (command.expect === "answer" ? "text" : "observe"));
    openForm.hidden = true;
    ["min", "max", "step", "placeholder", "inputmode"].forEach(function (name) { openInput.removeAttribute(name); });
    openInput.type = "text";
    if (widget === "buttons") {
      if (command.expect === "confirmation" || shownOptions.length === 0) renderOptions(command.options);
    } else if (widget === "observe") {
      renderObservation(command);
    } else {
      if (widget === "keypad") {
        openInput.type = "number";
        openInput.setAttribute("inputmode", "numeric");
        openInput.step = "any";
        if (command.low !== null && command.low !== undefined) openInput.min = String(command.low);
        if (command.high !== null && command.high !== undefined) openInput.max = String(command.high);
        if (openInput.min && openInput.max) openInput.placeholder = openInput.min + "–" + openInput.max;
      } else if (widget === "clock") {
        openInput.type = "time";
      }
      openForm.hidden = false;
    }
    openForm.dataset.widget = widget;
    return widget;
  }

  function startListen(command) {
    currentListen = command;
    renderWidget(command);
    if (!openForm.hidden) { openInput.value = ""; openInput.focus(); }
    listening.textContent = openForm.hidden ? ui.listening_closed : ui.listening;
    listening.hidden = false;
    setState(ui.your_turn);
    if (earlyAnswer !== null) {
      const early = earlyAnswer;
      earlyAnswer = null;
      answer(early.value, early.raw, early.channel);
      return;
    }
    const id = command.id;
    listenTimer = window.setTimeout(function () {
      if (currentListen !== null && currentListen.id === id) {
        stopListening();
        send({ type: "no_answer", command_id: id, reason: "timeout" });
        setState(ui.no_answer);
      }
    }, Math.max(0.2, command.timeout_s) * 1000);
  }

  // Get Up & Go stages and rehabilitation poses: a tablet cannot see them, so the
  // person beside the patient taps what they observe.
  function renderObservation(command) {
    const started = Date.now();
    const buttons = command.expect === "stage"
      ? [{ text: ui.stage_reached.replace("{stage}", command.target), percept: function () {
          return { type: "stage", stage: command.target, elapsed_s: (Date.now() - started) / 1000 };
        } }]
      : [
          { text: ui.pose_right, percept: function () { return { type: "pose", pose: command.target, correct: true }; } },
          { text: ui.pose_wrong, percept: function () { return { type: "pose", pose: command.target, correct: false, wrong_arms: ["left", "right"] }; } },
        ];
    optionsBox.textContent = "";
    buttons.forEach(function (spec, index) {
      const button = document.createElement("button");
      button.type = "button";
      button.className = "option";
      button.id = "option-" + index;
      button.textContent = spec.text;
      button.addEventListener("click", function () {
        if (currentListen === null || currentListen.id !== command.id) return;
        stopListening();
        const message = spec.percept();
        message.command_id = command.id;
        send(message);
        setState(ui.thanks);
      });
      optionsBox.appendChild(button);
    });
  }

  // Behaviours a tablet can carry out (by showing them); others fail, as the protocol says.
  const behaviorText = {
    configure: "",
    call_patient: ui.call_patient,
    call_doctor: ui.call_doctor,
    call_supervisor: ui.call_doctor,
    request_charge: ui.wait_charge,
    wait_charge: ui.wait_charge,
    pause: ui.paused,
    adapt: "",  // the patient's adaptation of one act (hriplan.adaptation): kept for its Say
  };
  // act id -> the speech rate its adapt behaviour asked for (a page's volume is at its top).
  const adaptedRate = {};

  function runBehavior(command) {
    const text = behaviorText[command.name];
    if (text === undefined) {
      send({ type: "failed", command_id: command.id, reason: "the tablet cannot run behaviour " + command.name });
      return;
    }
    if (command.name === "adapt") {
      const args = {};
      (Array.isArray(command.args) ? command.args : Object.entries(command.args || {}))
        .forEach(function (pair) { args[pair[0]] = pair[1]; });
      const rate = parseFloat(args.rate);
      if (args.act && rate > 0) adaptedRate[args.act] = rate;
    }
    // The behaviour's words were already spoken by the Say before it: only show them.
    if (text) actText.textContent = text;
    window.setTimeout(function () { send({ type: "done", command_id: command.id }); }, 300);
  }

  function handle(message) {
    switch (message.type) {
      case "say":
        earlyAnswer = null;
        if (message.lang) lang = message.lang;
        renderOptions([]);
        openForm.hidden = true;
        actText.textContent = message.text;
        setState(ui.listen_to_me);
        speak(message.text, message.lang, adaptedRate[message.act_id]).then(function () { send({ type: "done", command_id: message.id }); });
        break;
      case "show_options":
        renderOptions(message.options);
        send({ type: "done", command_id: message.id });
        break;
      case "clear_screen":
        clearScreen();
        send({ type: "done", command_id: message.id });
        break;
      case "listen":
        startListen(message);
        break;
      case "run_behavior":
        runBehavior(message);
        break;
      case "cancel":
        // The executor interrupted a command (patient away, stop, pause…): stop
        // speaking and close the question; the server has already ended it.
        if (window.speechSynthesis) window.speechSynthesis.cancel();
        earlyAnswer = null;
        if (currentListen !== null && currentListen.id === message.target_id) stopListening();
        renderOptions([]);
        openForm.hidden = true;
        break;
      case "call_supervisor":
        actText.textContent = message.message || ui.call_doctor;
        setState(ui.call_doctor);
        send({ type: "done", command_id: message.id });
        break;
      case "restore":
        // After a reload: put back what was on screen and re-run the open commands.
        clearScreen();
        if (message.text) actText.textContent = message.text;
        if (message.options) renderOptions(message.options);
        (message.pending || []).forEach(handle);
        break;
      case "status":
        if (message.status === "paused") setState(ui.paused);
        else if (message.status === "waiting") setState(ui.waiting);
        else if (message.status === "running") setState(ui.listen_to_me);
        break;
      case "ended":
        ended = true;
        stopListening();
        renderOptions([]);
        openForm.hidden = true;
        actText.textContent = message.text || ui.finished;
        setState(ui.finished);
        helpButton.disabled = true;
        changeButton.disabled = true;
        break;
      default:
        break;
    }
  }

  openForm.addEventListener("submit", function (event) {
    event.preventDefault();
    const text = openInput.value.trim();
    if (text) answer(text, text, "typed");
  });

  const changeButton = document.getElementById("change");
  changeButton.addEventListener("click", function () {
    send({ type: "response_change" });
    changeButton.disabled = true;
    setState(ui.change_noted);
  });

  helpButton.addEventListener("click", function () {
    send({ type: "doctor_requested" });
    setState(ui.help_coming);
  });

  // The server pings every heartbeatS; hearing nothing for three beats means the link is
  // dead (a network blip may leave a socket that never closes): drop it and reconnect
  // with the tablet's cookie (no new pairing code needed).
  let lastHeard = Date.now();
  function watchLink() {
    window.setInterval(function () {
      if (ended || socket === null || socket.readyState !== WebSocket.OPEN) return;
      if (Date.now() - lastHeard > 3 * heartbeatS * 1000) reconnectNow();
    }, 1000);
  }

  function reconnectNow() {
    const dead = socket;
    socket = null;
    if (dead) {
      dead.onclose = null;
      dead.onmessage = null;
      try { dead.close(); } catch (error) { /* already gone */ }
    }
    stopListening();
    setState(ui.reconnecting);
    window.setTimeout(connect, 1000);
  }

  function connect() {
    const scheme = window.location.protocol === "https:" ? "wss" : "ws";
    const opened = new WebSocket(scheme + "://" + window.location.host + "/ws/tablet");
    socket = opened;
    lastHeard = Date.now();
    opened.onopen = function () { lastHeard = Date.now(); setState(ui.waiting); };
    opened.onmessage = function (event) {
      lastHeard = Date.now();
      let message;
      try { message = JSON.parse(event.data); } catch (error) { return; }
      if (message.type === "ping") { send({ type: "pong" }); return; }
      if (message.type === "error") { window.console.warn("server refused a message:", message.error); return; }
      handle(message);
    };
    opened.onclose = function (event) {
      if (socket !== opened) return;
      stopListening();
      if (ended) return;
      if (event.code === 4401 || event.code === 4403) {
        setState(ui.not_paired);
        window.setTimeout(function () { window.location.reload(); }, 1500);
        return;
      }
      reconnectNow();
    };
  }

  if (window.speechSynthesis && window.speechSynthesis.getVoices) window.speechSynthesis.getVoices();
  connect();
  watchLink();
})();
