// Task editor: checks the YAML as you type, shows each checker message next to
// the line of the field it concerns, previews the nominal plan as dialogue, and
// saves the file as a new task.
"use strict";
(function () {
  const csrf = document.querySelector('meta[name="csrf-token"]').content;
  const $ = function (id) { return document.getElementById(id); };
  const textarea = $("yaml");
  let timer = null;
  let generation = 0;

  function postJson(url, body) {
    return fetch(url, {
      method: "POST",
      headers: { "Content-Type": "application/json", "X-CSRF-Token": csrf },
      body: JSON.stringify(body),
      credentials: "same-origin",
    }).then(function (response) {
      return response.json().then(function (data) { return { ok: response.ok, data: data }; });
    });
  }

  function renderIssues(issues) {
    const list = $("issues");
    list.textContent = "";
    issues.forEach(function (issue) {
      const li = document.createElement("li");
      li.className = "issue issue-" + (issue.severity || "error");
      const where = document.createElement("span");
      where.className = "issue-path";
      where.textContent = (issue.yaml_path || "(file)") + (issue.line ? " (line " + issue.line + ")" : "");
      li.appendChild(where);
      li.appendChild(document.createTextNode(": " + issue.message + (issue.hint ? " — hint: " + issue.hint : "")));
      if (issue.line) {
        li.style.cursor = "pointer";
        li.addEventListener("click", function () { selectLine(issue.line); });
      }
      list.appendChild(li);
    });
  }

  function selectLine(line) {
    const lines = textarea.value.split("\n");
    let start = 0;
    for (let i = 0; i < line - 1 && i < lines.length; i++) start += lines[i].length + 1;
    const end = start + (lines[line - 1] || "").length;
    textarea.focus();
    textarea.setSelectionRange(start, end);
  }

  function renderAnnotated(issues) {
    const box = $("annotated");
    box.textContent = "";
    const byLine = {};
    const unplaced = [];
    issues.forEach(function (issue) {
      if (issue.line) (byLine[issue.line] = byLine[issue.line] || []).push(issue);
      else unplaced.push(issue);
    });
    const lines = textarea.value.split("\n");
    const table = document.createElement("table");
    lines.forEach(function (text, index) {
      const number = index + 1;
      const here = byLine[number];
      // Show the lines with a message and two lines of context around them.
      const near = [number - 2, number - 1, number, number + 1, number + 2].some(function (n) { return byLine[n]; });
      if (!near) return;
      const row = document.createElement("tr");
      const num = document.createElement("td");
      num.className = "muted";
      num.textContent = number;
      const code = document.createElement("td");
      const pre = document.createElement("code");
      pre.textContent = text;
      code.appendChild(pre);
      const message = document.createElement("td");
      if (here) {
        here.forEach(function (issue) {
          const span = document.createElement("div");
          span.className = "field-issue";
          span.dataset.line = number;
          span.dataset.path = issue.yaml_path || "";
          span.textContent = "← " + (issue.yaml_path ? issue.yaml_path + ": " : "") + issue.message;
          message.appendChild(span);
        });
      }
      row.appendChild(num); row.appendChild(code); row.appendChild(message);
      table.appendChild(row);
    });
    unplaced.forEach(function (issue) {
      const row = document.createElement("tr");
      const cell = document.createElement("td");
      cell.colSpan = 3;
      cell.className = "field-issue";
      cell.textContent = (issue.yaml_path ? issue.yaml_path + ": " : "") + issue.message;
      row.appendChild(cell);
      table.appendChild(row);
    });
    box.appendChild(table);
  }

  function renderDialogue(dialogue) {
    const list = $("dialogue");
    list.textContent = "";
    (dialogue || []).forEach(function (turn) {
      const li = document.createElement("li");
      if (turn.speaker) {
        const who = document.createElement("span");
        who.className = "speaker";
        who.textContent = turn.speaker + ": ";
        li.appendChild(who);
      } else {
        li.className = "muted";
      }
      li.appendChild(document.createTextNode(turn.text));
      list.appendChild(li);
    });
  }

  // ----- the form: every text, point and limit, with its checker messages beside it
  let fields = [];
  let lastIssues = [];

  function pathParts(path) {
    const parts = [];
    (path || "").replace(/([^.\[\]]+)|\[(\d+)\]/g, function (_m, name, index) {
      parts.push(index !== undefined ? "[" + index + "]" : name);
      return "";
    });
    return parts;
  }

  function sharedPrefix(a, b) {
    let n = 0;
    while (n < a.length && n < b.length && a[n] === b[n]) n++;
    return n;
  }

  // The field an issue concerns: the one whose path shares the longest start with it.
  function fieldOfIssue(issue) {
    const target = pathParts(issue.yaml_path);
    let best = -1, bestLength = 0;
    fields.forEach(function (field, index) {
      const length = sharedPrefix(pathParts(field.path), target);
      if (length > bestLength) { best = index; bestLength = length; }
    });
    return best;
  }

  function renderForm() {
    const box = $("form-fields");
    box.textContent = "";
    const byField = {};
    lastIssues.forEach(function (issue) {
      const index = fieldOfIssue(issue);
      (byField[index] = byField[index] || []).push(issue);
    });
    function messages(list) {
      const holder = document.createElement("div");
      (list || []).forEach(function (issue) {
        const div = document.createElement("div");
        div.className = "field-issue form-issue";
        div.dataset.path = issue.yaml_path || "";
        div.textContent = "↑ " + (issue.yaml_path ? issue.yaml_path + ": " : "") + issue.message;
        holder.appendChild(div);
      });
      return holder;
    }
    box.appendChild(messages(byField[-1]));
    fields.forEach(function (field, index) {
      const row = document.createElement("div");
      row.className = "form-row";
      const label = document.createElement("label");
      label.className = "path";
      label.textContent = field.path + (field.line ? "  (line " + field.line + ")" : "");
      const input = document.createElement("input");
      input.type = field.numeric ? "number" : "text";
      input.value = field.value;
      input.dataset.path = field.path;
      input.className = "form-input";
      input.id = "field-" + index;
      label.htmlFor = input.id;
      input.addEventListener("change", function () { setField(field.path, input.value); });
      row.appendChild(label);
      row.appendChild(input);
      row.appendChild(messages(byField[index]));
      box.appendChild(row);
    });
  }

  function loadFields() {
    return postJson("/api/tasks/fields", { yaml: textarea.value }).then(function (result) {
      if (result.ok) {
        fields = result.data.fields;
        $("form-state").textContent = fields.length + " fields";
      } else {
        fields = [];
        $("form-state").textContent = "The form needs valid YAML: " + (result.data.detail || "");
      }
      renderForm();
    });
  }

  function setField(path, value) {
    postJson("/api/tasks/set-field", { yaml: textarea.value, path: path, value: value }).then(function (result) {
      if (!result.ok) { $("form-state").textContent = result.data.detail || "not changed"; return; }
      textarea.value = result.data.yaml;
      check();
    });
  }

  function check() {
    const mine = ++generation;
    $("check-state").textContent = "checking…";
    postJson("/api/tasks/check", { yaml: textarea.value, lang: $("preview-lang").value }).then(function (result) {
      if (mine !== generation) return;
      const data = result.data;
      const issues = data.issues || [];
      const errors = issues.filter(function (i) { return i.severity === "error"; }).length;
      const warnings = issues.length - errors;
      $("check-state").textContent = !result.ok ? (data.detail || "error")
        : (errors ? errors + " error(s)" : "no errors") + (warnings ? ", " + warnings + " warning(s)" : "");
      renderIssues(issues);
      renderAnnotated(issues);
      renderDialogue(data.dialogue);
      lastIssues = issues;
      loadFields();
      if (data.plan_message) {
        const li = document.createElement("li");
        li.className = "error";
        li.textContent = data.plan_message;
        $("dialogue").appendChild(li);
      }
    });
  }

  textarea.addEventListener("input", function () {
    if (timer !== null) window.clearTimeout(timer);
    timer = window.setTimeout(check, 400);
  });
  $("preview-lang").addEventListener("change", check);

  $("save").addEventListener("click", function () {
    $("save-result").textContent = "saving…";
    postJson("/api/tasks", { name: $("save-name").value, yaml: textarea.value }).then(function (result) {
      if (result.ok) {
        $("save-result").textContent = "saved as " + result.data.name + " — it is now in the console's task list";
        $("save-result").className = "notice";
      } else {
        $("save-result").textContent = result.data.detail || "not saved";
        $("save-result").className = "error";
        if (result.data.issues) { renderIssues(result.data.issues); renderAnnotated(result.data.issues); }
      }
    });
  });

  check();
})();
